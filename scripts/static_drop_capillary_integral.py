"""What the DI static drop's pressure jump is made of (docs/validation.md, "Session 11:
the reference radius"): runs `validate static_drop` (2D, diffuse) and prints, every 0.05,

    jump      the case's pressure jump (mean p inside r < R_e/2 minus outside r > 1.5 R_e)
    RC        equivalent radius of the model's own drop, C > 0
    S         kappa sum_i V_i |grad C_i|^2 / (2 pi RC) / sigma: the discrete surface tension of
              the Korteweg stress form (the jump of the traceless stress is kappa int C'^2/r dr)
    cin/cout  mean C inside r < R_e/2 / outside r > 1.5 R_e (Gibbs-Thomson: 1 + d, -1 + d,
              d = sigma / (4 beta R))
    band_eps  width of the band |C| < 0.76 over that of the tanh of width eps (2 sqrt2 eps)

    scripts/in-env python scripts/static_drop_capillary_integral.py N [--opt KEY=VALUE ...] [--json F]

(--opt as for `python -m psph validate`; stop=T ends the run at T.)
"""
import argparse
import json
import math

import numpy as np
from mpi4py import MPI

from psph.config import validate
from psph.parallel.comm import Comm
from psph.simulation import Simulation
from psph.validate import two_phase as tp


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("N", type=int)
    ap.add_argument("--opt", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument("--json")
    a = ap.parse_args()
    opts = dict(kv.split("=", 1) for kv in a.opt)
    opts.setdefault("model", "diffuse")
    stop = opts.pop("stop", None)
    cfg = validate(tp._static_build(a.N, opts))
    sim = Simulation(cfg, Comm(MPI.COMM_SELF))
    m = sim.model
    print(f"eps {m.eps:g} kappa {m.kappa:g} beta {m.beta:g} M {m.mobility:g} dx {m.dx:g} h {m.h:g}", flush=True)
    t_end = float(stop) if stop is not None else cfg["time"]["end"]
    every, nxt, rows = 0.05, 0.0, []
    while True:
        if sim.t >= nxt - 1e-12:
            P = sim.P
            fl = P.real("kind") == 0
            x, v, p, _, drop = tp._drop_state(sim)
            jump, Re = tp._jump(x, p, drop, m.dx, 2)
            C, V, g = P.real("C")[fl], P.real("vol")[fl], P.real("gC")[fl]
            RC = math.sqrt(V[C > 0].sum() / math.pi)
            S = m.kappa * (V * (g ** 2).sum(axis=1)).sum() / (2 * math.pi * RC)
            r = np.sqrt(((x - x[drop].mean(axis=0)) ** 2).sum(axis=1))
            band = V[np.abs(C) < 0.76].sum() / (2 * math.pi * RC)
            row = dict(t=sim.t, jump=jump, Re=Re, RC=RC, S=S / m.sigma, cin=float(C[r < 0.5 * Re].mean()),
                       cout=float(C[r > 1.5 * Re].mean()), band_eps=band / (2 * math.sqrt(2) * m.eps))
            rows.append(row)
            print(" ".join(f"{k} {val:.5g}" for k, val in row.items()), flush=True)
            nxt += every
        if sim.t >= t_end * (1 - 1e-12):
            break
        sim.advance(min(t_end, nxt))
    if a.json:
        with open(a.json, "w") as f:
            json.dump(rows, f, indent=0)


if __name__ == "__main__":
    main()
