"""The n = 2 stiffness of the discrete capillary force (psph/validate/stiffness.py), a static
measure: prints K / K_sharp per model and resolution, K_sharp the same measure's value for
the exact interface (0.9765 K_exact in 2D, 0.979 in 3D: the amplitudes are finite), and
K / K_exact as sessions 16-45 reported it.

    scripts/in-env python scripts/mode2_stiffness.py --resolution 20 --resolution 40 [--dim 3]
        [--model csf --model diffuse] [--opt KEY=VALUE ...] [--jitter J [--seed S]] [--json F]

--jitter J (csf): the fluid particles moved off the lattice by a Gaussian displacement of
rms J dx before the measure (a disordered arrangement, as a flow leaves it); the capillary
force is then the difference of two evaluations with sigma and 2 sigma.
"""
import argparse
import sys
import time

from measure_cli import add_measure_args, measure_opts, write_json
from psph.validate.stiffness import mode2_stiffness


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_measure_args(ap)
    ap.add_argument("--model", action="append", choices=("csf", "diffuse"))
    ap.add_argument("--jitter", type=float, default=0.0, help="rms displacement off the lattice, in dx (csf)")
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args()
    opts = measure_opts(ap, a)
    out = []
    for model in a.model or ["csf", "diffuse"]:
        for N in a.resolution or [20, 40]:
            t0 = time.perf_counter()
            try:
                r = mode2_stiffness(N, {**opts, "model": model}, dim=a.dim, jitter=a.jitter, seed=a.seed)
            except ValueError as e:  # an unused option, a bad value (the config's own messages)
                print(f"error: {e}", file=sys.stderr)
                return 2
            r["wall_time_s"] = time.perf_counter() - t0
            out.append(r)
            print(f"{model:8s} {a.dim}D N = {N:3d}, jitter {a.jitter:g} dx: K / K_sharp = {r['stiffness_ratio']:.4f} "
                  f"(fit residual {r['fit_residual']:.3f}; K / K_exact {r['stiffness_ratio_line']:.4f}, as in "
                  f"sessions 16-45, where the exact interface gives {r['sharp_line']:.4f}; "
                  f"{r['wall_time_s']:.0f} s)", flush=True)
    write_json(a, out)


if __name__ == "__main__":
    sys.exit(main())
