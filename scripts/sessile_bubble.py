"""2D sessile gas half-bubble on a wall (diffuse interface): the equilibrium contact
angle against the set one (interface.contact_angle, measured through the liquid).

    NUMBA_NUM_THREADS=1 python scripts/sessile_bubble.py THETA [T_END] [FORM]

A gas half-disc (R = 0.3) sits on the lower wall of a periodic 1.6 x 0.8 box of
liquid; equal densities and viscosities (0.05), sigma = 1, no gravity, dx = 0.02,
h = 1.3 dx, eps = h, the default (acoustic) mobility.  Every 0.1 time units it
prints the base half-width b (C = 0 along the first fluid row), the height H
(C = 0 on the axis) and the cap's angle through the gas 2 atan(H / b) (a circular
cap); through the liquid it is 180 deg minus that.  A set angle of 30 deg (a
hydrophilic wall) must bead the gas up (liquid angle < 90), 150 must spread it.
FORM: stress (default) or potential.  docs/validation.md has the measured angles.
"""
import math
import os
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

import numpy as np  # noqa: E402
from mpi4py import MPI  # noqa: E402

from psph.config import validate  # noqa: E402
from psph.parallel.comm import Comm  # noqa: E402
from psph.simulation import Simulation  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from contact_angle_2d import crossing  # noqa: E402  (the C = 0 crossing, shared with the 2D bench)

theta = float(sys.argv[1])
t_end = float(sys.argv[2]) if len(sys.argv) > 2 else 2.0
form = sys.argv[3] if len(sys.argv) > 3 else "stress"
dx, R, xc = 0.02, 0.3, 0.8
raw = {
    "dim": 2,
    "domain": {"lo": [0.0, 0.0], "hi": [1.6, 0.8], "periodic": [True, False]},
    "resolution": {"dx": dx, "h_factor": 1.3, "kernel": "wendland_c2"},
    "phases": {"liq": {"rho0": 1.0, "mu": 0.05}, "gas": {"rho0": 1.0, "mu": 0.05}},
    "eos": {"sound_speed": 10.0, "background_pressure": 40.0},
    "interface": {"model": "diffuse", "sigma": 1.0, "liquid": "liq", "contact_angle": theta, "form": form},
    "fluid": [{"shape": {"difference": [{"all": True}, {"circle": {"center": [xc, 0.0], "radius": R}}]},
               "phase": "liq"},
              {"shape": {"circle": {"center": [xc, 0.0], "radius": R}}, "phase": "gas"}],
    "walls": [{"faces": ["y-", "y+"]}],
    "time": {"end": t_end},
}
sim = Simulation(validate(raw), Comm(MPI.COMM_WORLD))


def measure():
    P = sim.P
    x, C, fl = P.real("x"), P.real("C"), P.real("kind") == 0
    row = fl & (np.abs(x[:, 1] - dx / 2) < 0.25 * dx) & (x[:, 0] > xc)
    b = crossing(x[row, 0], C[row]) - xc
    col = fl & (np.abs(x[:, 0] - xc) < 0.75 * dx)
    H = crossing(x[col, 1], C[col], last=True)
    return b, H, math.degrees(2 * math.atan2(H, b))


print(f"set contact angle {theta:g} deg (through the liquid), form {form}, mobility {sim.model.mobility:.3g}, "
      f"eps {sim.model.eps:.3g}", flush=True)
t0, t_next = time.time(), 0.0
while sim.t < t_end - 1e-12:
    sim.advance(t_end)
    if sim.t >= t_next - 1e-12:
        b, H, ag = measure()
        print(f"t {sim.t:.2f}  b {b:.4f}  H {H:.4f}  angle through the gas {ag:.1f}  through the liquid "
              f"{180 - ag:.1f}  ({time.time() - t0:.0f} s)", flush=True)
        t_next += 0.1
