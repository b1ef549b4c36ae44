"""The csf curvature form's curvature on the static drops' lattices, both divergences
(docs/validation.md, Session 46 §1): kappa R averaged over the interface (weights V_i |n_i|),
exact 1 (2D circle) / 2 (3D sphere).  One step of the case per entry; seconds each in 2D,
up to a minute in 3D at N = 20.

    scripts/in-env python scripts/lattice_curvature.py --dim 2 --resolution 16 --resolution 40 \
        [--opt colour_smoothing=0] [--json F]
"""
import argparse
import sys

from measure_cli import add_measure_args, measure_opts, write_json
from psph.validate.lattice_curvature import mean_curvature


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_measure_args(ap)
    a = ap.parse_args()
    opts = measure_opts(ap, a)
    case = "static_drop" if a.dim == 2 else "static_drop_3d"
    out = []
    for N in a.resolution or [16, 20, 24, 30, 40]:
        try:
            t, ad = (mean_curvature(case, N, opts, tang) for tang in (True, False))
        except ValueError as e:  # an option the case does not take, a bad value
            print(f"error: {e}", file=sys.stderr)
            return 2
        out.append({"case": case, "N": N, "opts": opts, "kappaR_tangential": t, "kappaR_adami": ad,
                    "exact": a.dim - 1.0})
        print(f"{case} N = {N:3d} {opts}: kappa R / {a.dim - 1} = {t / (a.dim - 1):.4f} (tangential), "
              f"{ad / (a.dim - 1):.4f} (Adami)", flush=True)
    write_json(a, out)


if __name__ == "__main__":
    sys.exit(main())
