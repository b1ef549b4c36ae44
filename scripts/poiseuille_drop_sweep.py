"""Drop size x capillary number sweep of configs/poiseuille_drop.yaml (issue 7:
"drop velocity and deformation over time for several sizes and Ca"; the trend
of Griggs, Zinchenko & Davis 2007 and paper Fig. 14-18).

    scripts/in-env python scripts/poiseuille_drop_sweep.py run [--jobs 2] [--root runs/poiseuille_sweep]
    scripts/in-env python scripts/poiseuille_drop_sweep.py report [--root ...] [--json F] [--png F]

`run` starts the runs of RUNS below (one process each, --jobs at a time; a run
whose folder already holds drop_summary.json is skipped, a run cut short is
continued with --restart latest).  `report` reads every run folder and prints a
markdown table: the drop speed U_d (mean of drops.csv's vx over the last quarter
of the run) against the small-drop limit 1 - lam (a/H)^2 / (3 lam + 2) and
against the matrix's centreline speed U_c measured in the same run far from the
drop (|x - c_x| > 2a, |y| < a/4, mean over the snapshots of the last quarter:
the drop's resistance slows the whole periodic, body-force-driven channel, so
the two ratios differ for large drops), the deformation D (signed: + for a drop
long along the flow, - for one long across the gap), and the tip
distances front / rear of the last snapshot (psph.diagnostics.drops.axial_extent:
a pointed front and a flattened rear give front > rear).  It writes the numbers
as JSON and a picture: U_d / U_c against a/H per Ca, D and the tips against Ca,
and the mid-plane section of each drop at the end.

Every run: CSF unless said, lam = 1, Re = 0.1, N = 10 per diameter, the
config's background pressure 0.5 sigma / h.
"""
from __future__ import annotations

import argparse
import concurrent.futures as cf
import csv
import glob
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

# name, a/H, Ca, interface model, end time (in a / U_c).  N / aH must be an integer
# (N = 10): the gap is then a whole number of spacings (config check).
RUNS = [
    ("p033_ca01", 1 / 3, 0.1, "csf", 3.0),
    ("p033_ca05", 1 / 3, 0.5, "csf", 3.0),
    ("p05_ca01", 0.5, 0.1, "csf", 1.5),
    ("p05_ca03", 0.5, 0.3, "csf", 2.5),
    ("p05_ca05", 0.5, 0.5, "csf", 3.0),
    ("p05_ca09", 0.5, 0.9, "csf", 3.0),
    ("p0625_ca01", 0.625, 0.1, "csf", 6.0),
    ("p0625_ca05", 0.625, 0.5, "csf", 12.0),
    ("p0625_ca09", 0.625, 0.9, "csf", 12.0),
    ("p0714_ca01", 5 / 7, 0.1, "csf", 6.0),
    ("p0714_ca05", 5 / 7, 0.5, "csf", 6.0),
    ("p0625_ca05_di", 0.625, 0.5, "diffuse", 6.0),
]


def _command(name, aH, Ca, model, end, root, restart):
    cmd = [sys.executable, "-m", "psph", str(ROOT / "configs" / "poiseuille_drop.yaml"),
           "--set", f"params.aH={aH!r}", "--set", f"params.Ca={Ca}", "--set", f"interface.model={model}",
           "--out", str(Path(root) / name), "--end-time", str(end)]
    return cmd + (["--restart", "latest"] if restart else [])


def run(args):
    root = Path(args.root)
    root.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ, NUMBA_NUM_THREADS="1")

    def one(spec):
        name = spec[0]
        d = root / name
        if (d / "drop_summary.json").exists():
            return f"{name}: done before (skipped)"
        restart = (d / "checkpoints").is_dir() and any((d / "checkpoints").glob("ckpt_*.h5"))
        with open(root / f"{name}.log", "a") as log:
            rc = subprocess.call(_command(*spec, root, restart), stdout=log, stderr=subprocess.STDOUT, env=env)
        return f"{name}: exit {rc}"

    with cf.ThreadPoolExecutor(max_workers=args.jobs) as ex:
        for msg in ex.map(one, sorted(RUNS, key=lambda r: -r[4])):  # the longest first
            print(msg, flush=True)


def _snapshots(d, a=1.0):
    """Per snapshot: (t, U_c far from the drop, front, rear, section of the drop)."""
    import h5py

    from psph.diagnostics.drops import axial_extent, circular_mean, unwrap

    cfg = _resolved(d)
    Lx = float(cfg["domain"]["hi"][0]) - float(cfg["domain"]["lo"][0])
    dx = float(cfg["resolution"]["dx"])
    lengths = np.array([Lx, 1.0, float(cfg["domain"]["hi"][2]) - float(cfg["domain"]["lo"][2])])
    periodic = (True, False, True)
    lo = np.array([float(v) for v in cfg["domain"]["lo"]])
    out = []
    for f in sorted(glob.glob(f"{d}/snap_*.h5")):
        with h5py.File(f, "r") as h:
            t = float(h.attrs["time"])
            x, v = np.array(h["x"]), np.array(h["v"])
            ph, kind = np.array(h["phase"]), np.array(h["kind"])
            C = np.array(h["C"]) if cfg["interface"]["model"] == "diffuse" else None
        fl = kind == 0
        # the drop: its phase (csf); C > 0 (diffuse: the C = 0 level is the interface, and the
        # particles labelled with the drop's phase drift across it), as drops.csv takes it
        drop = fl & ((ph == 1) if C is None else (C > 0.0))
        vol = np.ones(int(drop.sum()))
        c = circular_mean(x[drop], vol, lo, lengths, periodic)
        xu = unwrap(x[drop], c, lengths, periodic)
        c = xu.mean(axis=0)
        front, rear = axial_extent(xu, c, dx, 0)
        sep = (x[:, 0] - c[0] + 0.5 * Lx) % Lx - 0.5 * Lx
        far = fl & ~drop & (np.abs(sep) > 2 * a) & (np.abs(x[:, 1]) < 0.25 * a)
        mid = np.abs(xu[:, 2] - c[2]) < dx
        out.append((t, float(v[far, 0].mean()), front, rear, (xu[mid, 0] - c[0], xu[mid, 1])))
    return out


def _resolved(d):
    import yaml

    return yaml.safe_load(open(Path(d) / "config.resolved.yaml"))


def report(args):
    root = Path(args.root)
    res = []
    for name, aH, Ca, model, end in RUNS:
        d = root / name
        if not (d / "drops.csv").exists():
            print(f"{name}: no drops.csv (not run)")
            continue
        rows = list(csv.DictReader(open(d / "drops.csv")))
        t = np.array([float(r["t"]) for r in rows])
        vx = np.array([float(r["vx"]) for r in rows])
        D = np.array([float(r["D"]) for r in rows])
        ang = np.array([float(r["angle"]) for r in rows])
        # D with the sign of the orientation: + long along the flow, - long across the gap
        D = np.where(np.abs(np.nan_to_num(ang)) <= 45.0, D, -D)
        ncomp = max(int(r["n_components"]) for r in rows)
        T = t[-1]
        late = t >= 0.75 * T
        snaps = _snapshots(d)
        Uc = float(np.mean([s[1] for s in snaps if s[0] >= 0.75 * T - 1e-9]))
        lam = 1.0
        ref = 1.0 - lam * aH * aH / (3 * lam + 2)
        Ud = float(vx[late].mean())
        res.append({
            "name": name, "a_over_H": aH, "Ca": Ca, "model": model, "t_end": float(T),
            "U_d": Ud, "U_d_small_drop": ref, "U_c_measured": Uc, "U_d_over_U_c_measured": Ud / Uc,
            "U_d_first_half_to_last_quarter": float(vx[late].mean() - vx[(t > 0.25 * T) & (t <= 0.5 * T)].mean()),
            "D_late": float(D[late].mean()), "D_end": float(D[-1]),
            "D_growth_last_quarter": float(D[-1] - D[late][0]),
            "front_end": snaps[-1][2], "rear_end": snaps[-1][3], "components_max": ncomp,
            "series": {"t": t[::10].tolist(), "vx": vx[::10].tolist(), "D": D[::10].tolist()},
            "_section": snaps[-1][4],
        })
    print("| a/H | Ca | model | t end | U_d | small-drop limit | U_d / U_c(measured) | U_c(measured) | D (late, signed) | front / rear at the end |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in res:
        print(f"| {r['a_over_H']:.3g} | {r['Ca']} | {r['model']} | {r['t_end']:.1f} | {r['U_d']:.3f} "
              f"| {r['U_d_small_drop']:.3f} ({100 * (r['U_d'] / r['U_d_small_drop'] - 1):+.1f} %) "
              f"| {r['U_d_over_U_c_measured']:.3f} | {r['U_c_measured']:.3f} | {r['D_late']:+.4f} "
              f"| {r['front_end']:.2f} / {r['rear_end']:.2f} |")
    if args.json:
        Path(args.json).write_text(json.dumps([{k: v for k, v in r.items() if not k.startswith("_")} for r in res],
                                              indent=1) + "\n")
        print("wrote", args.json)
    if args.png:
        _plot(res, args.png)
        print("wrote", args.png)


def _plot(res, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    csf = [r for r in res if r["model"] == "csf"]
    secs = [r for r in res if r["a_over_H"] >= 0.6][:6]
    fig = plt.figure(figsize=(14, 8))
    gs = fig.add_gridspec(2, 6, height_ratios=[1.0, 0.9])
    ax = fig.add_subplot(gs[0, 0:2])
    s = np.linspace(0, 0.75, 50)
    ax.plot(s, 1 - s * s / 5, "k:", lw=1, label="small-drop limit (lam = 1)")
    for k, Ca in enumerate(sorted({r["Ca"] for r in csf})):
        rr = sorted((r for r in csf if r["Ca"] == Ca), key=lambda r: r["a_over_H"])
        ax.plot([r["a_over_H"] for r in rr], [r["U_d_over_U_c_measured"] for r in rr], "o-", color=f"C{k}",
                label=f"U_d / U_c(measured), Ca = {Ca}")
        ax.plot([r["a_over_H"] for r in rr], [r["U_d"] for r in rr], "x:", color=f"C{k}", lw=0.8)
    ax.set_xlabel("a / H"); ax.set_ylabel("drop speed (x: U_d / U_c drop-free)"); ax.legend(fontsize=7)
    ax.set_title("drop speed (CSF, last quarter of each run)", fontsize=9)
    ax = fig.add_subplot(gs[0, 2:4])
    for aH in sorted({r["a_over_H"] for r in csf}):
        rr = sorted((r for r in csf if r["a_over_H"] == aH), key=lambda r: r["Ca"])
        ax.plot([r["Ca"] for r in rr], [r["D_late"] for r in rr], "o-", label=f"a/H = {aH:.3g}")
    ax.axhline(0, color="k", lw=0.5)
    ax.set_xlabel("Ca"); ax.set_ylabel("D (+ long along the flow, - across the gap)"); ax.legend(fontsize=7)
    ax.set_title("deformation (CSF)", fontsize=9)
    ax = fig.add_subplot(gs[0, 4:6])
    for aH in sorted({r["a_over_H"] for r in csf}):
        rr = sorted((r for r in csf if r["a_over_H"] == aH), key=lambda r: r["Ca"])
        ax.plot([r["Ca"] for r in rr], [r["front_end"] - r["rear_end"] for r in rr], "o-", label=f"a/H = {aH:.3g}")
    ax.set_xlabel("Ca"); ax.set_ylabel("front - rear tip distance / a"); ax.legend(fontsize=7)
    ax.set_title("pointed front, flat rear (end of run)", fontsize=9)
    for k, r in enumerate(secs):
        ax = fig.add_subplot(gs[1, k])
        xs, ys = r["_section"]
        ax.scatter(xs, ys, s=5, c="C3")
        H = 1.0 / r["a_over_H"]
        ax.axhline(H, color="k", lw=1); ax.axhline(-H, color="k", lw=1)
        ax.set_xlim(-1.5, 1.5); ax.set_ylim(-H - 0.1, H + 0.1); ax.set_aspect("equal")
        ax.set_title(f"a/H {r['a_over_H']:.3g}, Ca {r['Ca']}, {r['model']}\nt = {r['t_end']:.1f}, flow ->", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run")
    r.add_argument("--jobs", type=int, default=2)
    r.add_argument("--root", default="runs/poiseuille_sweep")
    q = sub.add_parser("report")
    q.add_argument("--root", default="runs/poiseuille_sweep")
    q.add_argument("--json", default=None)
    q.add_argument("--png", default=None)
    a = p.parse_args(argv)
    (run if a.cmd == "run" else report)(a)


if __name__ == "__main__":
    main()
