"""scripts/contact_angle_2d.py: the foot, height and contact angles it reads from a run's
snapshots, on a synthetic snapshot of a circular gas cap with a known angle."""
from __future__ import annotations

import importlib.util
import math
import re
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location("contact_angle_2d", ROOT / "scripts" / "contact_angle_2d.py")
ca = importlib.util.module_from_spec(spec)
spec.loader.exec_module(ca)


def _snapshot(run, theta_deg, R=2.0e-3, dx=1.0e-4, xo=4.5e-3, eps=7.0e-5):
    """A gas cap (C = -1) on the wall y = 0, centre (xo, R cos theta): theta through the water."""
    run.mkdir()
    (run / "config.resolved.yaml").write_text(yaml.safe_dump({"resolution": {"dx": dx}}))
    ax = (np.arange(90) + 0.5) * dx
    ay = (np.arange(-4, 80) + 0.5) * dx
    x = np.stack(np.meshgrid(ax, ay, indexing="ij"), axis=-1).reshape(-1, 2)
    yc = R * math.cos(math.radians(theta_deg))
    C = np.tanh((np.hypot(x[:, 0] - xo, x[:, 1] - yc) - R) / (math.sqrt(2) * eps))
    kind = (x[:, 1] < 0).astype(np.int8)
    with h5py.File(run / "snap_00000.h5", "w") as f:
        f.attrs["time"] = 0.0125
        f["x"], f["C"], f["kind"] = x, C, kind
    return R, yc, dx


@pytest.mark.parametrize("theta", [45.0, 60.0, 100.0])
def test_a_circular_cap_reads_its_angle_foot_and_height(tmp_path, monkeypatch, capsys, theta):
    R, yc, dx = _snapshot(tmp_path / "run", theta)
    monkeypatch.setattr(sys, "argv", ["contact_angle_2d.py", str(tmp_path / "run")])
    ca.main()
    out = capsys.readouterr().out
    m = re.search(r"t\s+12\.5 ms\s+foot ([\d.]+) / ([\d.]+) mm\s+height ([\d.]+) mm\s+angle_cap\s+([\d.]+)"
                  r"\s+angle_fit\s+([\d.]+) \(R ([\d.]+) mm\)", out)
    assert m, out
    right, left, H, cap, fit, Rfit = map(float, m.groups())
    foot = math.sqrt(R ** 2 - (dx / 2 - yc) ** 2) * 1e3  # the C = 0 circle on the first row
    assert abs(right - foot) < 0.01 and abs(left - foot) < 0.01, (right, left, foot)
    assert abs(H - (yc + R) * 1e3) < 0.01
    # the fit's own error on a clean cap: 0.2-1.3 deg at 45 / 60 / 100 deg (the band's lattice
    # sampling; its radius within 2 %); the runs' angles of docs/validation.md scatter by +-3 deg
    assert abs(fit - theta) < 2.0 and abs(Rfit - R * 1e3) < 0.05
    # the cap estimate from the first row's foot and the height: within a few degrees
    assert abs(cap - theta) < 3.0
    # the height-and-area angle (C < 0 counted on the lattice): within a degree
    m2 = re.search(r"angle_height\s+([\d.]+) \(area ([\d.]+) mm\^2\)", out)
    assert m2, out
    t = math.radians(theta)
    area = R ** 2 * (math.pi - t + math.sin(t) * math.cos(t)) * 1e6
    assert abs(float(m2.group(2)) - area) < 0.01 * area
    assert abs(float(m2.group(1)) - theta) < 1.0


@pytest.mark.parametrize("theta", [5.0, 30.0, 90.0, 150.0, 175.0])
def test_height_angle_inverts_the_cap_geometry(theta):
    t = math.radians(theta)
    R = 1.7e-3
    H, A = R * (1 + math.cos(t)), R ** 2 * (math.pi - t + math.sin(t) * math.cos(t))
    assert ca.height_angle(H, A) == pytest.approx(theta, abs=1e-6)
    assert math.isnan(ca.height_angle(0.0, A)) and math.isnan(ca.height_angle(H, float("nan")))


def test_a_folder_that_is_not_a_2d_run_is_refused(tmp_path, monkeypatch):
    monkeypatch.setattr(sys, "argv", ["contact_angle_2d.py", str(tmp_path)])
    with pytest.raises(SystemExit, match="not a run folder"):
        ca.main()
    _snapshot(tmp_path / "run3d", 60.0)
    (tmp_path / "run3d" / "config.resolved.yaml").write_text(yaml.safe_dump({"dim": 3, "resolution": {"dx": 1e-4}}))
    monkeypatch.setattr(sys, "argv", ["contact_angle_2d.py", str(tmp_path / "run3d")])
    with pytest.raises(SystemExit, match="not a 2D run"):
        ca.main()


def test_mismatch_counts_the_labels_that_disagree_with_the_colour(tmp_path):
    run = tmp_path / "run"
    _snapshot(run, 60.0)
    (run / "config.resolved.yaml").write_text(yaml.safe_dump(
        {"resolution": {"dx": 1.0e-4}, "phases": {"water": {}, "air": {}}, "interface": {"liquid": "water"}},
        sort_keys=False))  # (the phase index is the order in the file, as psph writes it)
    with h5py.File(run / "snap_00000.h5", "a") as f:
        C, kind = f["C"][:], f["kind"][:]
        phase = np.where(C > 0, 0, 1).astype(np.int8)  # water 0 where C > 0, air 1
        flip = np.flatnonzero(kind == 0)[:7]  # seven fluid particles relabelled
        phase[flip] = 1 - phase[flip]
        phase[kind == 1] = 0  # walls do not count
        f["phase"] = phase
    (row,) = ca.measure(str(run))
    assert row["mismatch"] == 7
    assert abs(row["angle_height"] - 60.0) < 1.0  # the angles are read from C, not the labels
    # the labels' own angle: seven of ~7,000 relabelled particles (in a corner, far from the
    # cap) do not move it off the cap's 60 deg
    assert abs(row["angle_labels"] - 60.0) < 1.5, row["angle_labels"]
