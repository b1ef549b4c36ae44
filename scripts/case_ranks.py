"""The validation cases' figures on 1 rank and on 2 (issue 5: "the same figures from 2
ranks as from 1 rank"), over whole runs, not the few steps of tests/mpi.

    scripts/in-env python scripts/case_ranks.py [--cases static_drop,square_drop,oscillating_drop]
        [--models csf,diffuse] [--resolution 20] [--resolution square_drop=24] [--ranks 2]
        [--opt key=value ...] [--json F]

Each case and model runs twice, `python -m psph validate CASE --resolution N --model M`
on one rank and under `mpirun -n R` (the slabs cut through the drop), and every scalar
metric both runs report is printed side by side with its relative difference
|a - b| / max(|a|, |b|).  Summation order differs between rank counts (the halo's
neighbours come in another order), so the two runs agree to round-off at first and
drift apart as far as the flow lets round-off grow: a figure that is a long-time
average (a late-mean pressure jump, a period) should agree to many digits, a single
end sample of a noisy spurious current less.  Figures that are round-off themselves
(the total momentum, ~1e-16 of its scale) differ by their own size: read their magnitude,
not their relative difference.  The runs go one after another (the
2-rank run takes both cores of a 2-core machine); their wall times are printed too.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def run(case, model, N, ranks, opts, out):
    cmd = [sys.executable, "-m", "psph", "validate", case, "--resolution", str(N), "--model", model,
           "--json", out, "--progress", "0"]
    for o in opts:
        cmd += ["--opt", o]
    if ranks > 1:
        cmd = ["mpirun", "-n", str(ranks)] + cmd
    p = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"case_ranks.py: {' '.join(cmd)} failed (exit {p.returncode}):\n{p.stderr[-2000:]}")
    with open(out) as f:
        d = json.load(f)
    return (d[0] if isinstance(d, list) else d), " ".join(cmd)


def scalars(metrics):
    return {k: float(v) for k, v in metrics.items()
            if isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(float(v))}


def rel(a, b):
    m = max(abs(a), abs(b))
    return 0.0 if m == 0.0 else abs(a - b) / m


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cases", default="static_drop,square_drop,oscillating_drop")
    ap.add_argument("--models", default="csf,diffuse")
    ap.add_argument("--resolution", action="append", default=[],
                    help="N for every case, or CASE=N for one (square_drop needs a multiple of 3: "
                         "N counts the square's side, 0.3 of the unit box); default 20, square_drop 24")
    ap.add_argument("--ranks", type=int, default=2)
    ap.add_argument("--opt", action="append", default=[], help="key=value, passed to every run")
    ap.add_argument("--json", help="write every pair of runs and their differences here")
    a = ap.parse_args(argv)
    if a.ranks < 2:
        ap.error("--ranks must be at least 2 (the comparison is against one rank)")
    # A bare N is every case's (the built-in square_drop=24 included); CASE=N wins over it.
    res, given = {"": 20, "square_drop": 24}, {}
    for r in a.resolution:
        case, _, n = r.rpartition("=")
        if not n.isdigit() or int(n) < 1:
            ap.error(f"--resolution {r!r}: expected N or CASE=N with N a positive integer")
        given[case] = int(n)
    if "" in given:
        res = {"": given[""]}
    res.update(given)
    results = []
    with tempfile.TemporaryDirectory() as tmp:
        for case in a.cases.split(","):
            N = res.get(case, res[""])
            for model in a.models.split(","):
                one, cmd1 = run(case, model, N, 1, a.opt, os.path.join(tmp, "one.json"))
                many, cmdn = run(case, model, N, a.ranks, a.opt, os.path.join(tmp, "many.json"))
                m1, mn = scalars(one["metrics"]), scalars(many["metrics"])
                keys = [k for k in m1 if k in mn]
                print(f"\n{case}, {model}, N = {N}: {one['steps']} / {many['steps']} steps, "
                      f"{one['wall_time_s']:.0f} s on 1 rank, {many['wall_time_s']:.0f} s on {a.ranks}")
                print(f"| metric | 1 rank | {a.ranks} ranks | relative difference |\n|---|---|---|---|")
                for k in keys:
                    print(f"| {k} | {m1[k]:.10g} | {mn[k]:.10g} | {rel(m1[k], mn[k]):.1e} |")
                results.append({"case": case, "model": model, "resolution": N, "ranks": a.ranks,
                                "commands": [cmd1, cmdn], "steps": [one["steps"], many["steps"]],
                                "wall_time_s": [one["wall_time_s"], many["wall_time_s"]],
                                "metrics_1": m1, f"metrics_{a.ranks}": mn,
                                "relative_difference": {k: rel(m1[k], mn[k]) for k in keys}})
    if a.json:
        with open(a.json, "w") as f:
            json.dump(results, f, indent=1)


if __name__ == "__main__":
    main()
