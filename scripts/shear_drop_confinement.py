"""Shear drop: steady deformation against the confinement a/H, extrapolated to
an unbounded drop.

    scripts/in-env python scripts/shear_drop_confinement.py RUN_DIR [RUN_DIR ...]
        [--window T0 T1] [--json FILE]

Each RUN_DIR is the ``--out`` folder of one ``configs/shear_drop.yaml`` run
(``drops.csv`` and ``config.resolved.yaml``).  For each run it prints the means
and standard deviations of D and of the orientation angle over G t in
[T0, T1] (default [1.5, 2.5]), and then fits, over all runs given,

    D(a/H) = D_inf * (1 + k (a/H)**3),

the leading wall correction of a drop midway between two plates in Stokes
flow (Shapira & Haber 1990 give its (a/H)**3 form), by least squares in
(a/H)**3 (a straight line D = D_inf + D_inf k (a/H)**3).  With three or more
gaps the residual says whether the data follow that form.  D_inf is the figure
to hold against Taylor's unbounded small-Ca value, printed beside it.

The runs must differ only in the gap (params.HR); the script refuses a set
whose other params differ (Ca, lam, N, LR, WR, hf), or whose numerics do (the
interface model and form, the kernel, the csf curvature form's divergence): the wall factor k depends on them
(session 44: k = 1.57 with the quintic and the curvature form, 1.86 with the
cubic and the stress form).
"""
from __future__ import annotations

import argparse
import csv
import json
import sys
from pathlib import Path

import numpy as np
import yaml

_SAME = ("Ca", "Re", "lam", "N", "LR", "WR", "hf")


def _load(run: Path, t0: float, t1: float) -> dict:
    for f in ("config.resolved.yaml", "drops.csv"):
        if not (run / f).is_file():
            raise SystemExit(f"{run}: no {f} (not the --out folder of a configs/shear_drop.yaml run?)")
    cfg = yaml.safe_load((run / "config.resolved.yaml").read_text())
    p = cfg["params"]
    t, D, ang = [], [], []
    with open(run / "drops.csv", newline="") as f:
        reader = csv.DictReader(f)
        missing = {"t", "D", "angle"} - set(reader.fieldnames or ())
        if missing:
            raise SystemExit(f"{run}/drops.csv: no column {', '.join(sorted(missing))}")
        for row in reader:
            t.append(float(row["t"]))
            D.append(float(row["D"]))
            ang.append(float(row["angle"]))
    t = np.asarray(t)
    D = np.asarray(D)
    ang = np.asarray(ang)
    sel = (t >= t0 - 1e-9) & (t <= t1 + 1e-9)
    if sel.sum() < 3:
        raise SystemExit(f"{run}: fewer than 3 drop samples in G t [{t0}, {t1}] "
                         f"(the run reached t = {t.max():.3f})")
    G = float(p["G"])
    return {
        "run": str(run), "model": cfg["interface"]["model"],
        "numerics": {"form": cfg["interface"].get("form"),
                     "kernel": cfg.get("resolution", {}).get("kernel"),
                     # the csf curvature form's divergence (session 46; a run of an earlier
                     # version has no key and used Adami's)
                     **({"curvature_divergence": cfg["interface"].get("curvature_divergence", "adami")}
                        if cfg["interface"]["model"] == "csf" and cfg["interface"].get("form") == "curvature"
                        else {})},
        "params": {k: p[k] for k in _SAME if k in p}, "aH": float(p["a"]) / float(p["H"]),
        "D_taylor": float(p["D_taylor"]), "theta_taylor": float(p["theta_taylor"]),
        "samples": int(sel.sum()), "t_end": float(t.max()) * G,
        "D": float(D[sel].mean()), "D_std": float(D[sel].std()),
        # (the angle is NaN while the drop is still round, at t = 0)
        "angle": float(np.nanmean(ang[sel])), "angle_std": float(np.nanstd(ang[sel])),
        "D_drift": float(np.polyfit(t[sel] * G, D[sel], 1)[0]),  # per shear time
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("runs", nargs="+", type=Path)
    ap.add_argument("--window", nargs=2, type=float, default=(1.5, 2.5), metavar=("T0", "T1"))
    ap.add_argument("--json", type=Path)
    a = ap.parse_args(argv)
    rows = [_load(r, *a.window) for r in a.runs]
    ref = rows[0]
    for r in rows[1:]:
        if (r["params"] != ref["params"] or r["model"] != ref["model"]
                or r["numerics"] != ref["numerics"]):
            print(f"error: {r['run']} differs from {ref['run']} in more than the gap: "
                  f"{r['model']} {r['numerics']} {r['params']} against "
                  f"{ref['model']} {ref['numerics']} {ref['params']}",
                  file=sys.stderr)
            return 2
    rows.sort(key=lambda r: r["aH"])
    print(f"model {ref['model']} ({ref['numerics']['form']} form, {ref['numerics']['kernel']}), "
          f"{ref['params']}, window G t in [{a.window[0]}, {a.window[1]}]")
    print(f"{'a/H':>7} {'D':>8} {'std':>7} {'dD/d(Gt)':>9} {'angle':>7} {'std':>5}  vs Taylor")
    for r in rows:
        print(f"{r['aH']:7.4f} {r['D']:8.4f} {r['D_std']:7.4f} {r['D_drift']:9.4f} "
              f"{r['angle']:7.2f} {r['angle_std']:5.2f}  {100 * (r['D'] / r['D_taylor'] - 1):+6.1f} %")
    out = {"window": list(a.window), "runs": rows}
    if len({r["aH"] for r in rows}) >= 2:
        x = np.array([r["aH"] ** 3 for r in rows])
        y = np.array([r["D"] for r in rows])
        slope, icept = np.polyfit(x, y, 1)
        resid = y - (icept + slope * x)
        k = slope / icept
        dt = ref["D_taylor"]
        print(f"fit D = D_inf (1 + k (a/H)^3): D_inf = {icept:.4f} "
              f"({100 * (icept / dt - 1):+.1f} % against Taylor's {dt:.4f}), k = {k:.2f}, "
              f"max |residual| = {np.abs(resid).max():.2e}"
              + ("" if len(rows) > 2 else " (two gaps: exact by construction)"))
        out["fit"] = {"D_inf": float(icept), "k": float(k), "max_abs_residual": float(np.abs(resid).max()),
                      "D_inf_vs_taylor": float(icept / dt - 1)}
    if a.json:
        a.json.write_text(json.dumps(out, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
