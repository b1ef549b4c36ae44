"""Where psph's time goes on a validate case (one rank, one thread): solver timers + cProfile.

    scripts/in-env env NUMBA_NUM_THREADS=1 PYTHONPATH=benchmarks/.psph-src/<sha> \\
        python benchmarks/psph_profile.py taylor_green 50 [--steps 200] [--opt key=value ...]

Builds the case exactly as `python -m psph validate CASE --resolution N` does,
runs a few warm-up steps (Numba cache load), then profiles --steps steps and
prints the solver's own stage timers and the top functions by total time.
"""
from __future__ import annotations

import argparse
import cProfile
import io
import pstats
import time

import yaml


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("case")
    ap.add_argument("N", type=int)
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--warmup", type=int, default=5)
    ap.add_argument("--opt", action="append", default=[])
    ap.add_argument("--top", type=int, default=25)
    args = ap.parse_args()

    import psph
    from psph.config import validate
    from psph.parallel.comm import world
    from psph.simulation import Simulation
    from psph.validate.cases import CASES

    opts = {k: yaml.safe_load(v) for k, v in (o.split("=", 1) for o in args.opt)}
    case = CASES[args.case]
    cfg = validate(case.build(args.N, opts), source=f"<profile {args.case}>")
    sim = Simulation(cfg, world())
    for _ in range(args.warmup):
        sim.advance(1e9)
    sim.solver.timers.clear()
    n = sim.n_global()
    pr = cProfile.Profile()
    t0 = time.perf_counter()
    pr.enable()
    for _ in range(args.steps):
        sim.advance(1e9)
    pr.disable()
    wall = time.perf_counter() - t0
    print(f"psph {psph.__file__}: {args.case} N={args.N}: {n} particles, {args.steps} steps, {wall:.2f} s "
          f"(under cProfile), {n * args.steps / wall:.3g} particle-steps/s")
    tim = dict(sim.solver.timers)
    tot = sum(tim.values())
    print(f"solver timers (sum {tot:.2f} s = {100 * tot / wall:.0f} % of the wall time):")
    for k, v in sorted(tim.items(), key=lambda kv: -kv[1]):
        print(f"  {k:12s} {v:7.2f} s  {100 * v / wall:5.1f} %")
    s = io.StringIO()
    pstats.Stats(pr, stream=s).sort_stats("tottime").print_stats(args.top)
    print(s.getvalue())


if __name__ == "__main__":
    main()
