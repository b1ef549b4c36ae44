"""`python -m psph validate CASE --resolution N --json F`, plus the CPU time of its time loop.

    NUMBA_NUM_THREADS=1 python benchmarks/psph_case.py CASE N --json F [--opt key=value ...]

Runs psph.validate.cases.run_case, the very function behind `python -m psph
validate` (same case build, same loop, same metrics, same JSON record), on one
rank.  run_case times its loop with time.perf_counter(); this wrapper lets that
clock also note time.process_time() at the same two instants, so the record
gains loop_cpu_s (the loop's CPU time), which a shared, busy machine inflates
far less than the wall time.  psph's code is not changed.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
import types


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("case")
    ap.add_argument("N", type=int)
    ap.add_argument("--json", required=True)
    ap.add_argument("--opt", action="append", default=[])
    args = ap.parse_args(argv)

    import yaml

    import psph
    import psph.validate.cases as cases
    from psph import log
    from psph.parallel.comm import world

    marks = []

    def perf_counter():
        t = time.perf_counter()
        marks.append((t, time.process_time()))
        return t

    cases.time = types.SimpleNamespace(perf_counter=perf_counter)
    comm = world()
    log.setup(comm.rank, comm.size, all_ranks=None)
    opts = {k: yaml.safe_load(v) for k, v in (o.split("=", 1) for o in args.opt)}
    r = cases.run_case(args.case, args.N, comm, opts)
    (w0, c0), (w1, c1) = marks[0], marks[1]  # the two clock reads around run_case's loop
    assert abs((w1 - w0) - r["wall_time_s"]) < 1e-9, "run_case's timing changed; update benchmarks/psph_case.py"
    r["loop_cpu_s"] = c1 - c0
    r["psph_file"] = psph.__file__
    mt = ", ".join(f"{k} {v:.4g}" if isinstance(v, float) else f"{k} {v}" for k, v in r["metrics"].items())
    print(f"{args.case} N={args.N}: {r['particles']} particles, {r['steps']} steps, {r['wall_time_s']:.2f} s "
          f"(CPU {r['loop_cpu_s']:.2f} s), {r['particle_steps_per_s']:.3g} particle-steps/s; {mt}", flush=True)
    with open(args.json, "w") as fh:
        json.dump([r], fh, indent=2, default=float)
    return 0


if __name__ == "__main__":
    sys.exit(main())
