"""Contact angle of a 2D gas cap on the plate y = 0 from a run's snapshots (the diffuse
colour C: gas -1, water +1; a csf run's colour, the phase 0 / 1, is read as -1 / +1):
scripts/pinned_bubble2d.yaml, scripts/sessile_bubble2d.yaml.

    scripts/in-env python scripts/contact_angle_2d.py RUN_DIR [RUN_DIR ...] [--xo 0.0045] [--ymin 0.001]

Per snapshot:
- foot: the C = 0 crossing along the first fluid row (y = dx/2) on each side of x = xo,
  interpolated linearly; for a cap on the slot's rim the rim is at 1 mm;
- angle_cap: the circular cap's angle through the water from the foot b and the height H
  (C = 0 on the axis x = xo): 180 - 2 atan(H / b) (biased by the first row's height dx/2);
- angle_fit: a circle fitted (algebraic least squares) to the interface band |C| < 0.5 at
  ymin < y < 7.5 mm, away from the wall's own profile; through the water arccos(yc / R);
- angle_height: the angle of the circular cap with the measured height H and the gas's
  area A above the plate (dx^2 per fluid particle with C < 0 at y > 0, the contour H is
  read on; not the sum of (1 - C)/2, which the equilibrium start's bulk shift of C biases
  by a few mm^2): H = R (1 + cos t),
  A = R^2 (pi - t + sin t cos t), so H^2 / A fixes t.  Neither the foot nor the wall's
  own profile enters, so a wide interface does not bias it (angle_cap reads the foot on the
  first row, where a wide profile spreads);
- mismatch: fluid particles whose phase label disagrees with the sign of C (gas-labelled with
  C > 0, or the liquid's with C < 0).  The labels carry the particles' masses and rest
  densities, C the capillary force: where C diffuses through the particles instead of moving
  with them (a large mobility, session 38) the two part, and the angles above, read from C,
  no longer say where the gas's mass is;
- angle_labels: angle_height from the labels instead of C (the last gas-to-liquid change of
  label up the axis, and dx^2 per gas-labelled particle above the plate): where the mass is.
Sessions 37-38, docs/validation.md.
"""
import argparse
import glob
import math
import os
import sys

import h5py
import numpy as np
import yaml


def crossing(s, c, last=False):
    """s where c crosses 0 upwards (gas to water, linear interpolation), the first or the last."""
    o = np.argsort(s)
    s, c = s[o], c[o]
    i = np.flatnonzero((c[:-1] < 0) & (c[1:] >= 0))
    if not len(i):
        return float("nan")
    k = i[-1] if last else i[0]
    return s[k] - c[k] * (s[k + 1] - s[k]) / (c[k + 1] - c[k])


def height_angle(H, A):
    """Angle through the water (degrees) of the circular gas cap of height H and area A on a
    plane (bisection: H^2 / A falls monotonically from 4 / pi at 0 to 0 at 180 degrees)."""
    if not (H > 0 and A > 0):
        return float("nan")
    target = H * H / A
    g = lambda t: (1 + math.cos(t)) ** 2 / (math.pi - t + math.sin(t) * math.cos(t))
    if target >= g(1e-9):
        return 0.0
    lo, hi = 1e-9, math.pi - 1e-9
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if g(mid) > target else (lo, mid)
    return math.degrees(0.5 * (lo + hi))


def circle_angle(x, C, ymin):
    sel = (np.abs(C) < 0.5) & (x[:, 1] > ymin) & (x[:, 1] < 0.0075)
    X, Y = x[sel, 0], x[sel, 1]
    if len(X) < 6:
        return float("nan"), float("nan")
    D, E, F = np.linalg.lstsq(np.stack([X, Y, np.ones_like(X)], axis=1), -(X ** 2 + Y ** 2), rcond=None)[0]
    xc, yc = -D / 2, -E / 2
    R = math.sqrt(xc ** 2 + yc ** 2 - F)
    return math.degrees(math.acos(max(-1.0, min(1.0, yc / R)))), R


def measure(d, xo=0.0045, ymin=0.001):
    """Per snapshot of the run folder d: a dict of t, foot_right, foot_left, height, angle_cap,
    angle_fit, fit_radius, area, angle_height (SI units, angles in degrees), mismatch and
    angle_labels (-1 and nan where the snapshot has no phase or the config no
    interface.liquid).  SystemExit with a message for a folder that is not a 2D run with C in
    its snapshots."""
    cfg_path = os.path.join(d, "config.resolved.yaml")
    snaps = sorted(glob.glob(os.path.join(d, "snap_*.h5")))
    if not os.path.isfile(cfg_path) or not snaps:
        sys.exit(f"contact_angle_2d.py: error: {d} is not a run folder with snapshots "
                 f"(config.resolved.yaml and snap_*.h5)")
    cfg = yaml.safe_load(open(cfg_path))
    if cfg.get("dim", 2) != 2 or "C" not in cfg.get("output", {}).get("fields", ["C"]):
        sys.exit(f"contact_angle_2d.py: error: {d} is not a 2D run with the colour C in its snapshots")
    dx = float(cfg["resolution"]["dx"])
    names = list(cfg.get("phases", {}))
    itf_liquid = (cfg.get("interface") or {}).get("liquid")
    liquid = names.index(itf_liquid) if itf_liquid in names else None
    out = []
    for f in snaps:
        with h5py.File(f, "r") as hf:
            t = float(hf.attrs["time"])
            x, C, kind = hf["x"][:], hf["C"][:], hf["kind"][:]
            phase = hf["phase"][:] if "phase" in hf else None
        fl = kind == 0
        x, C = x[fl], C[fl]
        if (cfg.get("interface") or {}).get("model") == "csf":
            C = 2.0 * C - 1.0  # (the csf colour is the phase, 1 / 0: onto the diffuse one's +1 / -1)
        mismatch, angle_labels = -1, float("nan")
        if phase is not None and liquid is not None:
            wet = phase[fl] == liquid
            mismatch = int(np.count_nonzero(wet & (C < 0)) + np.count_nonzero(~wet & (C > 0)))
            # the same height-and-area angle from the labels (+1 liquid, -1 gas) instead of C
            lab = np.where(wet, 1.0, -1.0)
            col_l = (np.abs(x[:, 0] - xo) < 0.75 * dx) & (x[:, 1] > 0)
            H_l = crossing(x[col_l, 1], lab[col_l], last=True)
            angle_labels = height_angle(H_l, float(np.count_nonzero(~wet & (x[:, 1] > 0))) * dx * dx)
        row = np.abs(x[:, 1] - dx / 2) < 0.25 * dx
        feet = []
        for side in (1.0, -1.0):
            s = side * (x[row, 0] - xo)
            feet.append(crossing(s[s > 0], C[row][s > 0]))
        col = (np.abs(x[:, 0] - xo) < 0.75 * dx) & (x[:, 1] > 0)
        H = crossing(x[col, 1], C[col], last=True)
        b = 0.5 * (feet[0] + feet[1])
        cap = 180.0 - math.degrees(2 * math.atan2(H, b))
        fit, R = circle_angle(x, C, ymin)
        area = float(np.count_nonzero((C < 0) & (x[:, 1] > 0))) * dx * dx
        out.append(dict(t=t, foot_right=feet[0], foot_left=feet[1], height=H, angle_cap=cap, angle_fit=fit,
                        fit_radius=R, area=area, angle_height=height_angle(H, area), mismatch=mismatch,
                        angle_labels=angle_labels, dx=dx))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--xo", type=float, default=0.0045, help="the cap's axis [m]")
    ap.add_argument("--ymin", type=float, default=0.001, help="lowest interface point of the circle fit [m]")
    a = ap.parse_args()
    for d in a.runs:
        rows = measure(d, a.xo, a.ymin)
        print(f"{d} (dx {rows[0]['dx']:g} m)")
        for r in rows:
            print(f"  t {r['t'] * 1e3:6.1f} ms  foot {r['foot_right'] * 1e3:.3f} / {r['foot_left'] * 1e3:.3f} mm  "
                  f"height {r['height'] * 1e3:.3f} mm  "
                  f"angle_cap {r['angle_cap']:5.1f}  angle_fit {r['angle_fit']:5.1f} (R {r['fit_radius'] * 1e3:.2f} mm)  "
                  f"angle_height {r['angle_height']:5.1f} (area {r['area'] * 1e6:.2f} mm^2)"
                  + (f"  mismatch {r['mismatch']}  angle_labels {r['angle_labels']:5.1f}" if r["mismatch"] >= 0 else ""))


if __name__ == "__main__":
    main()
