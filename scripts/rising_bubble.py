"""Rise of a 2D air bubble in water against the background pressure p_b.

    scripts/in-env python scripts/rising_bubble.py [--pb 1000,250,50] [--model diffuse] [--end 0.02]

Runs scripts/rising_bubble2d.yaml once per p_b (one rank each, in turn; about
2.5 min each on one core) into runs/rising_bubble/<model>_pb<p_b>/ and prints
the centroid's rise and the bubble's velocity every 5 ms, next to the
drag-free rise of a 2D cylinder released from rest (added mass = displaced
mass: a = g (rho_l - rho_g) / (rho_l + rho_g), y - y0 = a t^2 / 2), the
upper bound of the early motion.
"""
import argparse
import csv
import pathlib
import subprocess
import sys

HERE = pathlib.Path(__file__).resolve().parent
CONFIG = HERE / "rising_bubble2d.yaml"


def series(path):
    with open(path) as f:
        rows = [r for r in csv.DictReader(f) if r["label"] == "0"]
    return [(float(r["t"]), float(r["cy"]), float(r["vy"])) for r in rows]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--pb", default="1000,250,50", help="background pressures [Pa], comma-separated")
    ap.add_argument("--model", default="diffuse", choices=["diffuse", "csf"])
    ap.add_argument("--end", type=float, default=0.02, help="end time [s]")
    ap.add_argument("--out", default="runs/rising_bubble")
    a = ap.parse_args()
    g, rl, rg = 9.81, 1000.0, 1.0
    acc = g * (rl - rg) / (rl + rg)
    for pb in a.pb.split(","):
        out = pathlib.Path(a.out) / f"{a.model}_pb{pb}"
        cmd = [sys.executable, "-m", "psph", str(CONFIG), "--out", str(out), "--overwrite",
               "--set", f"eos.background_pressure={pb}", "--set", f"interface.model={a.model}",
               "--end-time", str(a.end)]
        run = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        if run.returncode != 0:
            sys.exit(f"{' '.join(cmd)} failed (exit {run.returncode}):\n{run.stderr[-2000:]}")
        s = series(out / "bubble_components.csv")
        t0, y0, _ = s[0]
        print(f"{a.model}, p_b = {pb} Pa:")
        nxt = 0.005
        for t, y, v in s:
            if t >= nxt - 1e-9:
                print(f"  t = {t * 1e3:5.1f} ms: rise {(y - y0) * 1e3:.3f} mm (drag-free {0.5 * acc * t * t * 1e3:.3f}),"
                      f" v = {v:.3f} m/s")
                nxt += 0.005


if __name__ == "__main__":
    main()
