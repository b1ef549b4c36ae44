"""Time the kernel-value pass (smoothing.pair_wf_into) against its version at a git revision.

    scripts/in-env python scripts/bench_kernel_pass.py [REV]      (default REV: c506cfb)

Both passes run in this process, alternating, best of 7, on a jittered lattice (3D: 18^3
points, 2D: 120^2; h = 1.8 / 1.725 dx, list radius 2.2 h), for each kernel; prints ns per
listed pair, the ratio and the largest relative difference of W and W'/r (docs/benchmarks.md,
session 17: 3D ~1.25 x, 2D ~1 x, values bit-identical).
"""
import importlib.util
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

from psph.kernels import smoothing as new
from psph.kernels.neighbours import build_neighbour_list

rev = sys.argv[1] if len(sys.argv) > 1 else "c506cfb"
root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
try:
    src = subprocess.run(["git", "-C", root, "show", f"{rev}:psph/kernels/smoothing.py"], check=True,
                         capture_output=True, text=True).stdout
except subprocess.CalledProcessError as e:
    sys.exit(f"bench_kernel_pass.py: cannot read psph/kernels/smoothing.py at {rev!r}: {e.stderr.strip()}")
tmp = tempfile.TemporaryDirectory()  # (removed at exit, with the Numba cache it gets)
path = os.path.join(tmp.name, "smoothing_at_rev.py")
with open(path, "w") as f:
    f.write(src)
spec = importlib.util.spec_from_file_location("smoothing_at_rev", path)
old = importlib.util.module_from_spec(spec)
sys.modules["smoothing_at_rev"] = old
spec.loader.exec_module(old)

rng = np.random.default_rng(1)
for dim, n1, hf in ((3, 18, 1.8), (2, 120, 1.725)):
    g = np.arange(n1) / n1
    x = np.stack(np.meshgrid(*([g] * dim), indexing="ij"), -1).reshape(-1, dim)
    x = x + 0.05 / n1 * rng.standard_normal(x.shape)
    x = np.ascontiguousarray(np.hstack([x, np.zeros((x.shape[0], 3 - dim))]))
    h = hf / n1
    off, nbr = build_neighbour_list(x, x.shape[0], x.shape[0], 2.2 * h)
    for name in ("cubic_spline", "wendland_c2", "quintic_spline"):
        kid = new.KERNELS[name].kid
        bufs = {k: (np.empty(nbr.shape[0]), np.empty(nbr.shape[0])) for k in ("old", "new")}
        best = {"old": np.inf, "new": np.inf}
        for rep in range(8):  # (the first of each compiles)
            for k, mod in (("old", old), ("new", new)):
                t = time.perf_counter()
                mod.pair_wf_into(kid, dim, h, x, off, nbr, x.shape[0], *bufs[k])
                if rep:
                    best[k] = min(best[k], time.perf_counter() - t)
        (w0, f0), (w1, f1) = bufs["old"], bufs["new"]
        print(f"{dim}D {name:15s} {nbr.shape[0]:8d} pairs  {rev}: {best['old'] / nbr.shape[0] * 1e9:5.1f} ns"
              f"  now: {best['new'] / nbr.shape[0] * 1e9:5.1f} ns  ratio {best['old'] / best['new']:.2f}"
              f"  max rel diff W {np.abs(w0 - w1).max() / np.abs(w0).max():.1e}"
              f" W'/r {np.abs(f0 - f1).max() / np.abs(f0).max():.1e}", flush=True)
