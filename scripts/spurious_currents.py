"""Where the static drop's spurious currents are (docs/validation.md, session 17).

Runs the 2D static_drop case (psph/validate/two_phase.py: R = 0.25, nu = 0.05, sigma = 1) and
prints every 0.1 up to its end, as capillary numbers mu |u| / sigma: the maximum over all
particles, the rms speed in the interface layer (|r - R| < 2 h about the drop's centroid), its
radial part, and the rms speeds inside (r < R - 2 h) and outside (r > R + 2 h) the layer, with
the distance of the fastest particle from the centre in units of R.

    scripts/in-env python scripts/spurious_currents.py N [case options key=value ...]

e.g. `... spurious_currents.py 20 model=diffuse`, `... 20 pb_factor=2`.  Measured (session 17,
N = 20, t in [0.5, 1]): CSF max 1.8-3.4e-3, layer rms 0.9-1.2e-3 (mostly radial), inside
2-4e-4; DI max 1.8-7.2e-4, layer rms 0.3-3.6e-4 and decaying.  Both ring alike (the pressure
jump's late std ~8 % of sigma / R), so the CSF figure is the layer's own jitter.
"""
import sys

import numpy as np

from psph.config import validate
from psph.parallel.comm import serial
from psph.simulation import Simulation
from psph.validate import two_phase as tp
from psph.validate.cases import Options, unused_options

if len(sys.argv) < 2 or not sys.argv[1].isdigit() or int(sys.argv[1]) < 4:
    sys.exit("usage: spurious_currents.py N [case options key=value ...]  (N >= 4: particles per diameter)")
N = int(sys.argv[1])
try:
    opts = Options(kv.split("=", 1) for kv in sys.argv[2:])
except ValueError:
    sys.exit("spurious_currents.py: case options are key=value pairs")
try:
    raw = tp.CASES["static_drop"].build(N, opts)
except ValueError as e:  # (a non-numeric value of a numeric option)
    sys.exit(f"spurious_currents.py: bad option value: {e}")
unused = unused_options(opts)
if unused:
    sys.exit(f"spurious_currents.py: option(s) {', '.join(unused)} not used by static_drop")
try:
    cfg = validate(raw)
except ValueError as e:  # (ConfigError: a value the config schema refuses)
    sys.exit(f"spurious_currents.py: {e}")
sim = Simulation(cfg, serial())
mu, sigma, h = float(sim.model.mu[sim.model.liquid]), sim.model.sigma, sim.model.h
R = 0.25
t_end = float(raw["time"]["end"])
print("    t   Ca max   layer rms (radial)   inside rms  outside rms  r(max)/R")
for t_out in np.linspace(0.1, t_end, int(round(t_end / 0.1))):
    while sim.t < t_out * (1 - 1e-12):
        sim.advance(t_out)
    x, v, p, m, drop = tp._drop_state(sim)
    c = x[drop].mean(axis=0)
    r = np.sqrt(((x - c) ** 2).sum(axis=1))
    speed = np.sqrt((v ** 2).sum(axis=1))
    v_r = ((x - c) * v).sum(axis=1) / np.maximum(r, 1e-300)
    layer, inside, outside = np.abs(r - R) < 2 * h, r < R - 2 * h, r > R + 2 * h

    def rms(a, sel):
        return mu * float(np.sqrt((a[sel] ** 2).mean())) / sigma if sel.any() else float("nan")

    print(f"{sim.t:5.2f}  {mu * speed.max() / sigma:.2e}  {rms(speed, layer):.2e} ({rms(v_r, layer):.2e})"
          f"    {rms(speed, inside):.2e}    {rms(speed, outside):.2e}    {r[speed.argmax()] / R:.3f}", flush=True)
