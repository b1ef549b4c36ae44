"""Flow-rate sweep of configs/bubble.yaml (issue 7: "the trend of detached volume
with flow rate over at least three flow rates").

    scripts/in-env python scripts/bubble_flow_sweep.py run [--jobs 2] [--root runs/bubble_sweep] [--set KEY=VALUE ...]
    scripts/in-env python scripts/bubble_flow_sweep.py report [--root ...] [--json F] [--png F] [--from-json F]

`run` starts the runs of RUNS below (with the --set overrides: session 9 ran
`--set interface.form=potential --set eos.background_pressure=50`), one
single-rank process each, --jobs at a time, longest first (a folder whose detachments.csv holds a detachment is skipped; one cut short is continued with --restart latest;
--only NAME... picks members).  A run is stopped with SIGTERM (checkpoint
and summary written, exit 75) once its first detachment of at least MIN_VOLUME is confirmed in
detachments.csv (the monitor writes it after min_separation_time): the end times are upper bounds.  The Q = 100 cm^3/min member is the
default scene itself with a taller headspace (SWEEP_SETS); pointing --root's `q100` at runs/bubble
(a symlink) reuses the main command's run instead (its 15 mm top: the first detachment 1.5 ms
later with the same volume, sessions 26-27).  `report` prints a
markdown table per flow rate: the first detachment (time, volume, d_eq), its
ratio to Davidson & Schueler's V = 1.378 Q^1.2 g^-0.6 and to Tate's
pi d_o sigma / (drho g) (independent of Q), the growth time V/Q, the median foot
radius of the growth (a growth after a shed start-up piece counts from that
piece: the median is then over the bubble's own growth only approximately)
and the re-separations; it writes the numbers as JSON
and a picture of the detached volume against Q with both correlations.
"""
from __future__ import annotations

import argparse
import concurrent.futures as cf
import csv
import json
import signal
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

# name, Q [m^3/s], end time [s]: an upper bound; `run` stops a run (SIGTERM: checkpoint and
# summary written) once its first detachment of at least MIN_VOLUME is in detachments.csv.
# The stress scene detaches ~91 mm^3 at 100 cm^3/min (56.6 ms): the bounds allow for
# a volume up to ~1.5x that at 50 and 200 cm^3/min (session 28, the current defaults: 62.5 / 69.75 / 59.25 ms
# at 100 / 150 / 200 cm^3/min).
# Single-rank cost (2 runs on the 2 cores): ~5e4 particle-steps/s each, dt ~3.5 us (the gas's
# spurious speeds), so ~75 min to 58 ms at 200 cm^3/min and ~2 h to ~115 ms at 50.
RUNS = [
    ("q050", 8.333e-7, 0.150),
    ("q100", 1.667e-6, 0.070),
    ("q150", 2.500e-6, 0.085),  # session 28: its first neck reopened, pinch-off at 69.75 ms
    ("q200", 3.333e-6, 0.070),
]
# Every member runs with 3 mm more headspace: the pool (81 mm^2) rises by the volume of the gas
# in it, 2.2 mm by the first detachment at 200 cm^3/min, and at the default top (15 mm) it left
# through the top from ~90 ms at 100 cm^3/min (session 26; with 18 mm none left to 150 ms, session
# 27). The sweeps of sessions 9 and 12 ran with the 15 mm top and were not checked for water loss.
# A --set on the command line comes after these and wins.
SWEEP_SETS = ["params.top=0.018"]
ORDER = ("q050", "q150", "q200", "q100")  # longest first: two at a time finish together
G, SIGMA, DRHO, D_O = 9.81, 0.072, 999.0, 0.002
MIN_VOLUME = 5.0e-9  # configs/bubble.yaml diagnostics.bubbles.min_detached_volume


def run_one(root: Path, sets: list, name: str, q: float, end: float) -> str:
    out = root / name
    if first_detachment(out / "detachments.csv") is not None:
        return f"{name}: detached before, skipped"
    cmd = [sys.executable, "-m", "psph", str(ROOT / "configs/bubble.yaml"), "--set", f"params.Q={q}",
           "--set", f"time.end={end}", "--set", f"output.dir={out}"] + [a for kv in SWEEP_SETS + list(sets) for a in ("--set", kv)]
    if (out / "checkpoints").exists():
        cmd += ["--restart", "latest"]
    with open(root / f"{name}.log", "a") as log:
        proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, cwd=ROOT)
        stopped = False
        while proc.poll() is None:
            time.sleep(20)
            if not stopped and first_detachment(out / "detachments.csv") is not None:
                proc.send_signal(signal.SIGTERM)  # the run checkpoints, writes its summary, exits
                stopped = True
        rc = proc.wait()
    return f"{name}: exit {rc}" + (" (stopped after its first detachment)" if stopped else "")


def first_detachment(path: Path):
    """The first row of detachments.csv with at least MIN_VOLUME, or None."""
    if not path.exists():
        return None
    with open(path) as f:
        for e in csv.DictReader(f):
            try:
                if float(e["volume"]) >= MIN_VOLUME:
                    return e
            except (KeyError, ValueError):  # a row being written
                return None
    return None


def report(root: Path, json_path: str | None, png_path: str | None, from_json: str | None = None) -> None:
    rows = json.loads(Path(from_json).read_text()) if from_json else []
    for name, q, _ in ([] if from_json else RUNS):
        f = root / name / "bubble_summary.json"
        if not f.exists():
            print(f"{name}: no bubble_summary.json (not run or not finished)")
            continue
        s = json.loads(f.read_text())
        # the first detachment of at least MIN_VOLUME from detachments.csv: the same bound as the
        # config's diagnostics.bubbles.min_detached_volume, for runs made before that key existed
        det = root / name / "detachments.csv"
        events = [e for e in csv.DictReader(open(det))] if det.exists() else []
        big = [e for e in events if float(e["volume"]) >= MIN_VOLUME]
        s["detachments"] = len(big)
        if big:
            e = big[0]
            s.update(first_t=float(e["t"]), first_t_prev=float(e["t_prev_sample"]), first_volume=float(e["volume"]),
                     first_d_eq=float(e["d_eq"]),
                     first_foot_growth=float(e.get("foot_radius_growth") or "nan"))
        ds = 1.378 * q ** 1.2 * G ** -0.6
        tate = 3.141592653589793 * D_O * SIGMA / (DRHO * G)
        r = {"name": name, "Q_m3_s": q, "Q_cm3_min": q * 6e7, "detachments": s.get("detachments", 0),
             "reseparations": s.get("reseparations"), "davidson_schueler_mm3": ds * 1e9, "tate_mm3": tate * 1e9}
        if s.get("detachments"):
            r.update(t_ms=s["first_t"] * 1e3, t_prev_ms=s["first_t_prev"] * 1e3, volume_mm3=s["first_volume"] * 1e9,
                     d_eq_mm=s["first_d_eq"] * 1e3, growth_time_ms=s["first_volume"] / q * 1e3,
                     ratio_ds=s["first_volume"] / ds, ratio_tate=s["first_volume"] / tate,
                     foot_growth_mm=s.get("first_foot_growth", float("nan")) * 1e3)
        rows.append(r)
    print("| Q [cm^3/min] | first separation >= MIN_VOLUME [ms] | V [mm^3] | d_eq [mm] | V/Q [ms] | x DS | x Tate | DS [mm^3] | foot [mm] |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        if "volume_mm3" in r:
            print(f"| {r['Q_cm3_min']:.0f} | {r['t_prev_ms']:.2f}-{r['t_ms']:.2f} | {r['volume_mm3']:.1f} | "
                  f"{r['d_eq_mm']:.2f} | {r['growth_time_ms']:.1f} | {r['ratio_ds']:.2f} | {r['ratio_tate']:.2f} | "
                  f"{r['davidson_schueler_mm3']:.1f} | {r['foot_growth_mm']:.2f} |")
        else:
            print(f"| {r['Q_cm3_min']:.0f} | none | | | | | | {r['davidson_schueler_mm3']:.1f} | |")
    if json_path:
        Path(json_path).write_text(json.dumps(rows, indent=1))
    if png_path and rows:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        import numpy as np
        qq = np.linspace(0.5, 3.5, 50) * 1e-6
        fig, ax = plt.subplots(figsize=(5, 3.6))
        ax.plot(qq * 6e7, 1.378 * qq ** 1.2 * G ** -0.6 * 1e9, "k--", label="Davidson & Schueler")
        ax.axhline(rows[0]["tate_mm3"], color="k", ls=":", label="Tate (2 mm)")
        got = [r for r in rows if "volume_mm3" in r]
        ax.plot([r["Q_cm3_min"] for r in got], [r["volume_mm3"] for r in got], "o-", label="psph (first separation)")
        ax.set_xlabel("Q [cm$^3$/min]")
        ax.set_ylabel("detached volume [mm$^3$]")
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(png_path, dpi=120)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("what", choices=["run", "report"])
    ap.add_argument("--root", default="runs/bubble_sweep")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE",
                    help="config override for every run (repeatable)")
    ap.add_argument("--only", nargs="+", metavar="NAME", help="run only these members of RUNS (e.g. q150 q200)")
    ap.add_argument("--json")
    ap.add_argument("--png")
    ap.add_argument("--from-json", help="report: tabulate and plot the rows of an earlier --json "
                    "(e.g. one completed by hand with a member run elsewhere) instead of --root's runs")
    a = ap.parse_args()
    if a.from_json and not Path(a.from_json).is_file():
        ap.error(f"--from-json: no such file: {a.from_json}")
    root = Path(a.root)
    root.mkdir(parents=True, exist_ok=True)
    if a.what == "run":
        with cf.ThreadPoolExecutor(a.jobs) as ex:
            runs = sorted((r for r in RUNS if not a.only or r[0] in a.only), key=lambda r: ORDER.index(r[0]))
            for msg in ex.map(lambda r: run_one(root, a.sets, *r), runs):
                print(msg)
    else:
        report(root, a.json, a.png, a.from_json)


if __name__ == "__main__":
    main()
