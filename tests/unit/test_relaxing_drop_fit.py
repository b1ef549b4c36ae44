"""scripts/relaxing_drop_fit.py: the decay time and the offset fit recover known series."""
import csv
import importlib.util
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location("relaxing_drop_fit", ROOT / "scripts" / "relaxing_drop_fit.py")
fitmod = importlib.util.module_from_spec(spec)
spec.loader.exec_module(fitmod)


def _write_run(path: Path, t, D, sigma=10.0, mu=1.0, lam=1.0, radius=1.0, dim=3):
    path.mkdir()
    V = 4.0 * np.pi / 3.0 * radius ** 3 if dim == 3 else np.pi * radius ** 2
    with open(path / "drops.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["step", "t", "volume", "D", "angle"])
        for i, (ti, Di) in enumerate(zip(t, D)):
            # a drop gone past the sphere: D >= 0 with its major axis turned by 90 degrees
            w.writerow([i, ti, V, abs(Di), 0.0 if Di >= 0 else 90.0])
    cfg = {"dim": dim, "interface": {"sigma": sigma, "liquid": "drop"},
           "phases": {"matrix": {"rho0": 1.0, "mu": mu}, "drop": {"rho0": 1.0, "mu": lam * mu}}}
    (path / "config.resolved.yaml").write_text(yaml.safe_dump(cfg))


def test_stokes_decay_recovered(tmp_path):
    # tau for lam = 2: (mu a / sigma)(2 lam + 3)(19 lam + 16) / (40 (1 + lam)), radius 0.8
    tau = (1.0 * 0.8 / 10.0) * 7.0 * 54.0 / 120.0
    t = np.linspace(0.0, 3.0 * tau, 121)
    _write_run(tmp_path / "r", t, 0.1 * np.exp(-t / tau), lam=2.0, radius=0.8)
    tt, Ds, D, tau_T = fitmod.load(str(tmp_path / "r"))
    assert np.allclose(tau_T, tau)
    loc = fitmod.local_tau(tt, D, tau_T, tau / 2.0)
    assert len(loc) >= 5
    assert all(abs(w["ratio"] - 1.0) < 1e-6 for w in loc)
    f = fitmod.fit_offset(tt, Ds, tau_T, 0.1 * tau)
    assert abs(f["D_eq"]) < 2e-4 and abs(f["ratio"] - 1.0) < 0.01


def test_2d_uses_the_2d_mode2_time(tmp_path):
    # 2D, lam = 0.5, radius 1.5 (from the area): tau = mu a (1 + lam) / sigma, not the 3D law
    tau = 1.0 * 1.5 * 1.5 / 10.0
    t = np.linspace(0.0, 2.0 * tau, 81)
    _write_run(tmp_path / "r", t, 0.1 * np.exp(-t / tau), lam=0.5, radius=1.5, dim=2)
    tt, Ds, D, tau_T = fitmod.load(str(tmp_path / "r"))
    assert np.allclose(tau_T, tau)
    assert all(abs(w["ratio"] - 1.0) < 1e-6 for w in fitmod.local_tau(tt, D, tau_T, tau / 2.0))


def test_offset_past_the_sphere_recovered(tmp_path):
    # first-order decay to an oblate rest state (D_eq < 0): D crosses zero, the signed D keeps it
    tau = 0.3
    t = np.linspace(0.0, 1.2, 241)
    D = -0.025 + 0.125 * np.exp(-t / tau)
    _write_run(tmp_path / "r", t, D)
    tt, Ds, Dabs, tau_T = fitmod.load(str(tmp_path / "r"))
    assert Ds.min() < -0.02 and Dabs.min() >= 0.0
    f = fitmod.fit_offset(tt, Ds, tau_T, 0.05)
    assert abs(f["D_eq"] + 0.025) < 5e-4
    assert abs(f["tau"] - tau) / tau < 0.01
    # the local decay time of |D| shortens as D nears zero: not one exponential
    loc = fitmod.local_tau(tt, Dabs, tau_T, 0.1)
    assert loc[0]["tau"] > 1.5 * loc[4]["tau"]


def test_missing_or_short_run_is_refused_by_name(tmp_path, capsys):
    assert fitmod.main([str(tmp_path / "nothing")]) == 2
    assert "no drops.csv" in capsys.readouterr().err
    _write_run(tmp_path / "short", np.array([0.0, 0.1]), np.array([0.1, 0.05]))
    assert fitmod.main([str(tmp_path / "short")]) == 2
    assert "at least 5 samples" in capsys.readouterr().err


def test_offset_fit_recovered_far_below_the_data_and_edge_flagged(tmp_path):
    # a rest state further below the data than the data's own range: still found, not on the edge
    t = np.linspace(0.0, 0.3, 61)
    D = -0.08 + 0.18 * np.exp(-t / 0.5)
    _write_run(tmp_path / "far", t, D)
    tt, Ds, _, tau_T = fitmod.load(str(tmp_path / "far"))
    f = fitmod.fit_offset(tt, Ds, tau_T, 0.05)
    assert not f["at_edge"] and abs(f["D_eq"] + 0.08) < 2e-3
    # a straight line has no offset exponential: the scan's edge is reported, not a value
    _write_run(tmp_path / "line", t, 0.1 - 0.2 * t)
    tt, Ds, _, tau_T = fitmod.load(str(tmp_path / "line"))
    assert fitmod.fit_offset(tt, Ds, tau_T, 0.05)["at_edge"]


def test_sharp_reading_needs_a_periodic_box(tmp_path, capsys):
    # the walled scene's box (no domain block here) is refused by name, exit 2
    t = np.linspace(0.0, 0.5, 51)
    _write_run(tmp_path / "r", t, 0.1 * np.exp(-t / 0.3))
    assert fitmod.main([str(tmp_path / "r"), "--sharp"]) == 2
    assert "periodic" in capsys.readouterr().err


def test_sharp_reading_needs_equal_viscosities(tmp_path, capsys):
    t = np.linspace(0.0, 0.5, 51)
    _write_run(tmp_path / "r", t, 0.1 * np.exp(-t / 0.3), lam=2.0)
    cfg = yaml.safe_load((tmp_path / "r" / "config.resolved.yaml").read_text())
    cfg["domain"] = {"lo": [0.0] * 3, "hi": [4.0] * 3, "periodic": [True] * 3}
    (tmp_path / "r" / "config.resolved.yaml").write_text(yaml.safe_dump(cfg))
    assert fitmod.main([str(tmp_path / "r"), "--sharp"]) == 2
    assert "lam = 1" in capsys.readouterr().err
