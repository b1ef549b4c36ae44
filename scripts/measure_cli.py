"""The command line the static capillary measures share (scripts/mode2_stiffness.py,
scripts/lattice_curvature.py): repeatable --resolution, --dim, repeatable --opt KEY=VALUE
(the two-phase cases' options), --json."""
import argparse
import json


def add_measure_args(ap: argparse.ArgumentParser) -> None:
    ap.add_argument("--resolution", type=int, action="append", help="particles per diameter (repeatable)")
    ap.add_argument("--dim", type=int, default=2, choices=(2, 3))
    ap.add_argument("--opt", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument("--json")


def measure_opts(ap: argparse.ArgumentParser, a: argparse.Namespace) -> dict:
    """The --opt mapping; refuses a malformed --opt and a resolution below 4 (ap.error exits 2)."""
    bad = [kv for kv in a.opt if "=" not in kv]
    if bad:
        ap.error(f"--opt takes KEY=VALUE, got {bad[0]!r}")
    if any(N < 4 for N in a.resolution or []):
        ap.error("--resolution must be at least 4 particles per diameter")
    return dict(kv.split("=", 1) for kv in a.opt)


def write_json(a: argparse.Namespace, rows: list) -> None:
    """The records to --json, if given."""
    if a.json:
        with open(a.json, "w") as f:
            json.dump(rows, f, indent=1)
