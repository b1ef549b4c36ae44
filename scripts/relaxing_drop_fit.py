"""Relaxation of a deformed drop at rest (scripts/relaxing_drop.yaml): the decay of its
deformation against the Stokes law D(t) = D0 exp(-t/tau),
tau = (mu a / sigma)(2 lam + 3)(19 lam + 16) / (40 (1 + lam))  (Rallison 1980; Maffettone &
Minale 1998's f1; 2.1875 mu a / sigma at lam = 1), with a the drop's radius from its
measured volume at each sample.  In 2D (scripts/relaxing_drop2d.yaml) the ellipse (mode 2)
decays with tau = mu a (1 + lam) / sigma, a from the area (the stream-function solution for a
mode n: rate n sigma / (2 mu a (1 + lam))).

    scripts/in-env python scripts/relaxing_drop_fit.py RUN [RUN ...] [--window 0.04] [--sharp] [--json F]

It reads each run's drops.csv and config.resolved.yaml (sigma, the phases' mu) and prints
  - the local decay time over consecutive windows (a least-squares slope of ln D): a Stokes
    relaxation gives the same tau in every window;
  - the fit D(t) = D_eq + (D0' - D_eq) exp(-t/tau') over t >= t0 (D signed: D cos 2 angle,
    negative once the drop has gone past the sphere), i.e. first-order dynamics whose rest
    state is not the sphere (an elastic memory of the start's shape drives D_eq != 0).
  - with --sharp (periodic square or cube runs, lam = 1), each window also against the sharp
    drop's own decay at the window's D in the same box (scripts/relaxing_drop_flow.sharp_decay):
    the linear tau is the small-D limit only, and in 3D a sharp spheroid at D = 0.09 decays at
    0.88 of its box's linear rate (docs/validation.md "Session 43").
"""
import argparse
import csv
import json
import os
import sys

import numpy as np
import yaml


class RunError(ValueError):
    pass


def load(run):
    for name in ("drops.csv", "config.resolved.yaml"):
        if not os.path.isfile(os.path.join(run, name)):
            raise RunError(f"{run}: no {name} (a run folder of scripts/relaxing_drop.yaml is expected)")
    rows = list(csv.DictReader(open(os.path.join(run, "drops.csv"))))
    if len(rows) < 5 or not {"t", "D", "angle", "volume"} <= set(rows[0]):
        raise RunError(f"{run}/drops.csv: needs the columns t, D, angle, volume and at least 5 samples")
    t = np.array([float(r["t"]) for r in rows])
    D = np.array([float(r["D"]) for r in rows])
    ang = np.array([float(r["angle"]) if r["angle"] not in ("", "nan") else 0.0 for r in rows])
    ang = np.nan_to_num(ang)
    V = np.array([float(r["volume"]) for r in rows])
    cfg = yaml.safe_load(open(os.path.join(run, "config.resolved.yaml")))
    sigma = float(cfg["interface"]["sigma"])
    mus = {k: float(v["mu"]) for k, v in cfg["phases"].items()}
    liquid = cfg["interface"]["liquid"]
    mu_d = mus.pop(liquid)
    mu_m = list(mus.values())[0]
    lam = mu_d / mu_m
    a = _radius(V, int(cfg.get("dim", 3)))
    if int(cfg.get("dim", 3)) == 2:
        # 2D: mode n decays at n sigma / (2 mu a (1 + lam)), the ellipse is n = 2
        tau_T = mu_m * a * (1 + lam) / sigma
    else:
        tau_T = (mu_m * a / sigma) * (2 * lam + 3) * (19 * lam + 16) / (40 * (1 + lam))
    return t, D * np.cos(2.0 * np.radians(ang)), D, tau_T


def local_tau(t, D, tau_T, width, a_of=None):
    out = []
    edges = np.arange(0.0, t[-1] + 1e-12, width)
    for lo, hi in zip(edges[:-1], edges[1:]):
        m = (t >= lo - 1e-12) & (t <= hi + 1e-12) & (D > 0)
        if m.sum() < 3:
            continue
        slope = np.polyfit(t[m], np.log(D[m]), 1)[0]
        tau = -1.0 / slope if slope < 0 else float("inf")
        out.append(dict(t0=float(lo), t1=float(hi), D=float(D[m][0]), tau=float(tau),
                        ratio=float(tau / tau_T[m].mean()), D_mid=float(np.exp(np.log(D[m]).mean())),
                        a=float(a_of[m].mean()) if a_of is not None else None))
    return out


def _radius(V, dim):
    return np.sqrt(V / np.pi) if dim == 2 else (V / (4.0 * np.pi / 3.0)) ** (1.0 / 3.0)


def radius(run):
    """The drop's radius from its volume at each sample (drops.csv), as load() takes it."""
    rows = list(csv.DictReader(open(os.path.join(run, "drops.csv"))))
    V = np.array([float(r["volume"]) for r in rows])
    return _radius(V, int(yaml.safe_load(open(os.path.join(run, "config.resolved.yaml"))).get("dim", 3)))


def periodic_box(run):
    """(side, dim) of the run's fully periodic square or cube with lam = 1 (the sharp reference's
    uniform fluid), or RunError."""
    cfg = yaml.safe_load(open(os.path.join(run, "config.resolved.yaml")))
    mus = [float(p["mu"]) for p in cfg.get("phases", {}).values()]
    if len(mus) != 2 or abs(mus[0] / mus[1] - 1.0) > 1e-12:
        raise RunError(f"{run}: --sharp needs equal viscosities (lam = 1), the phases have mu {mus}")
    dim = int(cfg.get("dim", 3))
    dom = cfg.get("domain", {})
    lo, hi = np.array(dom.get("lo", [0.0] * dim), float), np.array(dom.get("hi", [0.0] * dim), float)
    side = hi - lo
    if not all(dom.get("periodic", [False] * dim)) or not np.allclose(side, side[0]):
        raise RunError(f"{run}: --sharp needs a fully periodic square or cube "
                       "(scripts/relaxing_drop2d.yaml, scripts/relaxing_drop_cube.yaml)")
    return float(side[0]), dim


_FLOW = []


def _flow():
    """scripts/relaxing_drop_flow.py as a module (loaded once)."""
    if _FLOW:
        return _FLOW[0]
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "relaxing_drop_flow", os.path.join(os.path.dirname(os.path.abspath(__file__)), "relaxing_drop_flow.py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    _FLOW.append(mod)
    return mod


def fit_offset(t, Ds, tau_T, t0):
    """Least squares of Ds = De + A exp(-t/tau) over t >= t0 (a scan in De, a linear fit of ln)."""
    m = t >= t0
    best = None
    lo = min(Ds[m].min(), 0.0)
    grid = np.linspace(lo - 2.0 * abs(Ds[m]).max() - 1e-3, Ds[m].min() - 1e-9, 12001)
    for De in grid:
        y = Ds[m] - De
        p = np.polyfit(t[m], np.log(y), 1)
        r = Ds[m] - (De + np.exp(p[1] + p[0] * t[m]))
        s = float(np.sqrt((r ** 2).mean()))
        if best is None or s < best[0]:
            best = (s, De, -1.0 / p[0], np.exp(p[1]))
    s, De, tau, A = best
    # a minimum on the scan's lower edge is no fit (the data are then nearer a straight line)
    return dict(t0=t0, D_eq=float(De), tau=float(tau), ratio=float(tau / tau_T[m].mean()),
                D0_fit=float(A + De), rms=s, at_edge=bool(De <= grid[1]))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--window", type=float, default=0.04)
    ap.add_argument("--fit-from", type=float, nargs="*", default=[0.05, 0.1])
    ap.add_argument("--sharp", action="store_true",
                    help="also read each window against the sharp drop's own decay at its D in the run's "
                         "periodic box (scripts/relaxing_drop_flow.sharp_decay; periodic square or cube, "
                         "lam = 1; one FFT solve per window)")
    ap.add_argument("--json")
    args = ap.parse_args(argv)
    rec = {}
    for run in args.runs:
        try:
            t, Ds, D, tau_T = load(run)
        except RunError as e:
            print(f"relaxing_drop_fit: {e}", file=sys.stderr)
            return 2
        print(f"{run}: {len(t)} samples to t = {t[-1]:.3f}, D0 = {D[0]:.4f}, "
              f"Stokes tau = {tau_T[0]:.4f} .. {tau_T[-1]:.4f} (a from the volume)")
        loc = local_tau(t, D, tau_T, args.window, radius(run))
        box = None
        if args.sharp:
            try:
                box, dim = periodic_box(run)
            except RunError as e:
                print(f"relaxing_drop_fit: {e}", file=sys.stderr)
                return 2
        for w in loc:
            extra = ""
            if box is not None:
                # the sharp drop's rate at the window's middle D, in the box of the run's side in radii
                w["sharp"] = _flow().sharp_decay(dim, box / w["a"], w["D_mid"])
                w["ratio_sharp"] = w["ratio"] * w["sharp"]
                extra = f"  tau / tau_sharp(D) {w['ratio_sharp']:.3f} (sharp: {1 / w['sharp']:.3f} tau_Stokes)"
            print(f"  t in [{w['t0']:.3f}, {w['t1']:.3f}]: D {w['D']:.5f}  tau {w['tau']:.4f}  "
                  f"tau / tau_Stokes {w['ratio']:.3f}" + extra)
        fits = [fit_offset(t, Ds, tau_T, t0) for t0 in args.fit_from if (t >= t0).sum() > 5]
        for f in fits:
            print(f"  fit t >= {f['t0']}: D_eq {f['D_eq']:+.5f} ({f['D_eq'] / D[0]:+.3f} D0), "
                  f"tau' {f['tau']:.4f} ({f['ratio']:.3f} tau_Stokes), rms {f['rms']:.1e}"
                  + ("  (D_eq at the scan's edge: not a fit)" if f["at_edge"] else ""))
        rec[run] = dict(t=t.tolist(), D_signed=Ds.tolist(), local=loc, fits=fits)
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(rec, fh, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
