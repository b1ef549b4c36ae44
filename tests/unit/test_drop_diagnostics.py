"""Drop diagnostics (psph/diagnostics/drops.py): shape moments of synthetic
ellipses and ellipsoids of known axes and angle, a drop across a periodic
boundary, components joined across it, and short runs of the drop scenes
(configs/shear_drop2d.yaml, shear_drop.yaml, poiseuille_drop.yaml) writing
drops.csv, with a restart that continues it."""
from __future__ import annotations

import copy
import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest
from mpi4py import MPI

from psph.config import ConfigError, load, validate
from psph.diagnostics.drops import (axial_extent, circular_mean, periodic_components, shape_moments, small_drop_velocity, taylor,
                                    unwrap)
from psph.geometry import lattice

ROOT = Path(__file__).resolve().parents[2]


def ellipse_points(axes, angle_deg, dx, centre):
    """Lattice points inside an ellipse (2D) / ellipsoid (3D) whose first axis is
    rotated by angle_deg from x towards y."""
    axes = np.asarray(axes, float)
    dim = axes.size
    R = float(axes.max()) + 2 * dx
    centre = np.asarray(centre, float)
    pts = lattice(centre - R, centre + R, dx)
    th = math.radians(angle_deg)
    rot = np.eye(dim)
    rot[:2, :2] = [[math.cos(th), -math.sin(th)], [math.sin(th), math.cos(th)]]
    body = (pts - centre) @ rot  # coordinates along the body axes
    return pts[((body / axes) ** 2).sum(axis=1) <= 1.0]


def shape_of(x, dx, **kw):
    n = x.shape[0]
    vol = np.full(n, dx ** x.shape[1])
    return shape_moments(x, vol, vol * 2.0, np.zeros_like(x), dx, **kw)


@pytest.mark.parametrize("angle", [30.0, -20.0, 60.0])
def test_ellipse_axes_deformation_and_angle(angle):
    dx = 0.02
    A, B = 1.2, 0.8
    s = shape_of(ellipse_points([A, B], angle, dx, [0.3, 0.1]), dx)
    assert s.axes[0] == pytest.approx(A, rel=0.01) and s.axes[1] == pytest.approx(B, rel=0.01)
    assert s.deformation == pytest.approx((A - B) / (A + B), abs=0.005)
    assert s.angle == pytest.approx(angle, abs=0.5)
    assert s.volume == pytest.approx(math.pi * A * B, rel=0.01)
    assert np.allclose(s.centroid, [0.3, 0.1], atol=0.2 * dx)


def test_circle_on_a_coarse_lattice_is_round():
    """12 particles per diameter: D of the lattice disc is close to 0 (the
    cell term dx^2/12 makes the lattice fill's radius that of the disc)."""
    dx = 1.0 / 6.0
    s = shape_of(ellipse_points([1.0, 1.0], 0.0, dx, [0.0, 0.0]), dx)
    assert abs(s.deformation) < 0.01
    assert s.axes[0] == pytest.approx(1.0, rel=0.03)


def test_ellipsoid_axes_deformation_angle_and_width():
    dx = 0.05
    L, B, W = 1.25, 0.8, 1.0
    x = ellipse_points([L, B, W], 35.0, dx, [0.0, 0.0, 0.0])
    s = shape_of(x, dx)
    assert s.axes == pytest.approx([L, B, W], rel=0.015)
    assert s.deformation == pytest.approx((L - B) / (L + B), abs=0.006)
    assert s.angle == pytest.approx(35.0, abs=0.5)
    assert s.volume == pytest.approx(4 / 3 * math.pi * L * B * W, rel=0.015)
    # the flow and gradient axes can be any pair: an ellipse in the x-z plane, angle towards z
    x2 = x[:, [0, 2, 1]]
    s2 = shape_of(x2, dx, flow_axis=0, gradient_axis=2)
    assert s2.deformation == pytest.approx(s.deformation, abs=1e-12)
    assert s2.angle == pytest.approx(35.0, abs=0.5)


def test_velocity_is_the_mass_weighted_mean():
    x = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    v = np.array([[1.0, 0.0], [3.0, 1.0], [0.0, 0.0]])
    m = np.array([1.0, 3.0, 0.0])
    s = shape_moments(x, np.ones(3), m, v, 0.1)
    assert np.allclose(s.velocity, [2.5, 0.75])


def test_drop_across_a_periodic_boundary():
    """An ellipse centred on the periodic face x = 0 of the box [0, 4) x [-2, 2):
    wrapped into the box it is two half-ellipses; unwrapped around a first guess
    (the circular mean) it is the ellipse again, with its centre near x = 0 (or 4)."""
    dx = 0.05
    lo, hi = np.array([0.0, -2.0]), np.array([4.0, 2.0])
    L = hi - lo
    per = (True, False)
    x = ellipse_points([0.9, 0.6], 25.0, dx, [0.0, 0.2])
    xw = x.copy()
    xw[:, 0] = np.mod(xw[:, 0], L[0])
    vol = np.full(len(x), dx * dx)
    ref = circular_mean(xw, vol, lo, L, per)
    assert min(abs(ref[0]), abs(ref[0] - 4.0)) < 0.05
    xu = unwrap(xw, ref, L, per)
    s = shape_of(xu, dx)
    t = shape_of(x, dx)
    assert s.deformation == pytest.approx(t.deformation, abs=1e-12)
    assert s.angle == pytest.approx(25.0, abs=0.5)
    assert min(abs(s.centroid[0]), abs(s.centroid[0] - 4.0)) < 1e-9
    # measured naively (wrapped) it would be two pieces far apart: a long, flat "drop"
    assert shape_of(xw, dx).deformation > 0.5
    # one component once joined across the boundary, two without periodicity
    lab = periodic_components(xw, 1.5 * dx, lo, hi, per)
    assert lab.max() == 0
    assert periodic_components(xw, 1.5 * dx, lo, hi, (False, False)).max() == 1


def test_two_components_and_corner_joins():
    dx = 0.05
    lo, hi = np.array([0.0, 0.0, 0.0]), np.array([3.0, 3.0, 3.0])
    a = ellipse_points([0.4, 0.4, 0.4], 0.0, dx, [1.0, 1.5, 1.5])
    b = ellipse_points([0.3, 0.3, 0.3], 0.0, dx, [2.2, 1.5, 1.5])
    x = np.concatenate([a, b])
    lab = periodic_components(x, 1.5 * dx, lo, hi, (True, True, True))
    assert lab.max() == 1
    assert np.all(lab[: len(a)] == 0) and np.all(lab[len(a):] == 1)
    # a sphere centred on a corner of a triply periodic box: 8 pieces, one component
    c = ellipse_points([0.4, 0.4, 0.4], 0.0, dx, [0.0, 0.0, 0.0]) % 3.0
    assert periodic_components(c, 1.5 * dx, lo, hi, (True, True, True)).max() == 0
    assert periodic_components(c, 1.5 * dx, lo, hi, (False, False, False)).max() == 7


def test_axial_extent_sees_a_pointed_front_and_a_flat_rear():
    """A bullet: half an ellipsoid of semi-axis 1.5 ahead of x = 0, half a sphere of
    radius 1 behind it (what the second moments would call a mildly long drop);
    the tips are found within half a spacing, about the volume centroid."""
    dx = 0.05
    pts = lattice(np.array([-1.1, -1.1, -1.1]), np.array([1.6, 1.1, 1.1]), dx)
    r2 = (pts[:, 1:] ** 2).sum(axis=1)
    ahead = pts[:, 0] >= 0
    inside = np.where(ahead, (pts[:, 0] / 1.5) ** 2 + r2 <= 1.0, pts[:, 0] ** 2 + r2 <= 1.0)
    x = pts[inside]
    c = x.mean(axis=0)  # equal volumes: the volume centroid, ahead of x = 0:
    # (1.5 * 3/8 * 1.5 - 3/8) / (1.5 + 1) = 0.1875 (half-bodies' centroids at 3/8 of their axes)
    assert c[0] == pytest.approx(0.1875, abs=0.01)
    front, rear = axial_extent(x, c, dx, flow_axis=0)
    assert front == pytest.approx(1.5 - c[0], abs=0.5 * dx)
    assert rear == pytest.approx(1.0 + c[0], abs=0.5 * dx)
    # along another axis the same body is symmetric
    f2, r2_ = axial_extent(x, c, dx, flow_axis=1)
    assert f2 == pytest.approx(1.0, abs=0.5 * dx) and r2_ == pytest.approx(1.0, abs=0.5 * dx)
    # a ring (nothing on its axis) has no tips; an empty set neither
    assert all(math.isnan(v) for v in axial_extent(x[np.abs(x[:, 0] - c[0]) > 2.0], c, dx))
    assert all(math.isnan(v) for v in axial_extent(np.zeros((0, 3)), c, dx))


def test_references():
    D, th = taylor(0.1, 1.0)
    assert D == pytest.approx(0.109375) and th == pytest.approx(38.73, abs=0.01)  # VALIDATION.md: 0.109, 38.7
    D, th = taylor(0.05, 1.0)
    assert D == pytest.approx(0.0547, abs=1e-4) and th == pytest.approx(41.9, abs=0.05)
    assert small_drop_velocity(0.5, 1.0) == pytest.approx(0.95)


# ----------------------------------------------------------------------------- the monitor in runs
def _run(cfg_path, tmp_path, steps, overrides=(), restart=None, out="out"):
    from psph.parallel.comm import Comm
    from psph.run import Runner

    cfg = load(cfg_path, overrides=list(overrides))
    r = Runner(cfg, Comm(MPI.COMM_SELF), out_dir=str(tmp_path / out), max_steps=steps, restart=restart)
    assert r.run() == 0
    return list(csv.DictReader(open(tmp_path / out / "drops.csv")))


def test_shear_drop2d_monitor_rows_and_restart(tmp_path):
    cfg = ROOT / "configs" / "shear_drop2d.yaml"
    sets = ["diagnostics.drop.every=1e-9", "params.N=8"]  # every step; a coarser drop for CI
    rows = _run(cfg, tmp_path, 4, sets)
    assert len(rows) == 5  # t = 0 and after each of the 4 steps
    n = int(rows[0]["n"])
    assert n == int((((lattice([0.0, -4.0], [8.0, 4.0], 0.25) - [4.0, 0.0]) ** 2).sum(axis=1) <= 1.0).sum())
    for r in rows:
        assert int(r["n"]) == n and int(r["n_components"]) == 1 and float(r["largest_fraction"]) == 1.0
        assert float(r["volume"]) == pytest.approx(math.pi, rel=0.05)
        assert float(r["cx"]) == pytest.approx(4.0, abs=1e-6) and abs(float(r["cy"])) < 1e-6
        assert 0.0 <= float(r["D"]) < 0.05
    assert float(rows[-1]["D"]) > float(rows[0]["D"])  # the shear has started to stretch it
    assert float(rows[-1]["angle"]) == pytest.approx(45.0, abs=5.0)  # the initial stretch is at 45 deg
    assert (tmp_path / "out" / "drops.png").exists()
    # restart from the checkpoint at step 4 and go on to step 6: the rows continue, none repeated
    rows2 = _run(cfg, tmp_path, 6, sets, restart="latest")
    t = [float(r["t"]) for r in rows2]
    assert len(rows2) == 7 and t == sorted(t) and len(set(t)) == 7
    assert rows2[:5] == rows
    # the monitor's checkpoint state is JSON
    from psph.io.checkpoint import find_latest_checkpoint, read_checkpoint
    from psph.parallel.comm import Comm

    _, meta = read_checkpoint(Comm(MPI.COMM_SELF), find_latest_checkpoint(Comm(MPI.COMM_SELF),
                                                                          tmp_path / "out" / "checkpoints"))
    assert json.loads(json.dumps(meta["drop"]))["centroid"][0] == pytest.approx(4.0, abs=1e-6)


def test_shear_drop2d_diffuse_selects_by_order_parameter(tmp_path):
    # (pure +-1 bulks: with interface.equilibrium_start, the default since session 18, the
    # drop keeps its labelled size, C > 0 on all 112 particles, and the phase and the colour
    # select the same set)
    rows = _run(ROOT / "configs" / "shear_drop2d.yaml", tmp_path, 2,
                ["interface.model=diffuse", "diagnostics.drop.every=1e-9", "interface.equilibrium_start=false"])
    n_phase = int((((lattice([0.0, -4.0], [8.0, 4.0], 1 / 6) - [4.0, 0.0]) ** 2).sum(axis=1) <= 1.0).sum())
    # C > 0 after the initial relaxation, not the phase label: the C = 0 level of the relaxed
    # profile lies inside the drop's outer particles (measured: 96 of the 112 drop particles)
    n = int(rows[0]["n"])
    assert 0.75 * n_phase <= n < n_phase, (n, n_phase)
    assert all(int(r["n"]) == n for r in rows)  # no particle crosses C = 0 in two steps
    assert int(rows[-1]["n_components"]) == 1


@pytest.mark.parametrize("name,velocity", [("shear_drop", False), ("poiseuille_drop", True)])
def test_3d_drop_scenes_write_rows(tmp_path, name, velocity):
    rows = _run(ROOT / "configs" / f"{name}.yaml", tmp_path, 2, ["diagnostics.drop.every=1e-9", "params.N=6"])
    assert len(rows) == 3
    H = 3.0 if name == "shear_drop" else 2.0
    dx = 1.0 / 3.0
    n_lat = int((((lattice([0.0, -H, 0.0], [6.0, H, 4.0], dx) - [3.0, 0.0, 2.0]) ** 2).sum(axis=1) <= 1.0).sum())
    assert int(rows[0]["n"]) == n_lat
    assert float(rows[0]["volume"]) == pytest.approx(n_lat * dx ** 3, rel=1e-9)  # m / rho0 at t = 0
    for r in rows:
        assert int(r["n_components"]) == 1 and int(r["n"]) == n_lat
        assert float(r["volume"]) == pytest.approx(n_lat * dx ** 3, rel=0.03)
        assert float(r["L"]) >= float(r["B"]) > 0 and float(r["W"]) > 0
        assert float(r["cy"]) == pytest.approx(0.0, abs=1e-6)
    if velocity:  # the drop starts with the parabola's mean over the sphere, 1 - (a/H)^2 / 5 = 0.95
        assert float(rows[0]["vx"]) == pytest.approx(0.95, abs=0.02)
    else:  # simple shear: the drop does not translate
        assert abs(float(rows[-1]["vx"])) < 1e-6


def test_drop_config_errors():
    raw = {"name": "d", "dim": 2, "domain": {"lo": [0, 0], "hi": [1, 1], "periodic": [True, True]},
           "resolution": {"dx": 0.1}, "phases": {"m": {"rho0": 1.0, "mu": 1.0}, "d": {"rho0": 1.0, "mu": 1.0}},
           "eos": {"sound_speed": 10.0},
           "fluid": [{"shape": {"all": True}, "phase": "m"}],
           "diagnostics": {"drop": {"enabled": True}}, "time": {"end": 1.0}}
    cfg = validate(copy.deepcopy(raw))
    assert cfg["diagnostics"]["drop"]["phase"] == "d"  # the phase that is not the first block's
    assert cfg["diagnostics"]["drop"]["every"] == pytest.approx(0.01)
    for key, val, where in (("phase", "oil", "diagnostics.drop.phase"),
                            ("gradient_axis", 0, "diagnostics.drop.gradient_axis"),
                            ("flow_axis", 2, "diagnostics.drop.flow_axis"),
                            ("reference_D", "Ca*2", "diagnostics.drop.reference_D")):
        bad = copy.deepcopy(raw)
        bad["diagnostics"]["drop"][key] = val
        with pytest.raises(ConfigError) as e:
            validate(bad)
        assert e.value.key == where


def test_numeric_keys_take_expressions_of_params():
    cfg = load(ROOT / "configs" / "shear_drop.yaml", overrides=["params.Ca=0.2"])
    p = cfg["params"]
    assert p["sigma"] == pytest.approx(5.0)  # mu_m G a / Ca
    assert cfg["interface"]["sigma"] == pytest.approx(5.0)
    assert cfg["walls"][1]["velocity"] == [pytest.approx(3.0), 0.0, 0.0]
    assert cfg["diagnostics"]["drop"]["reference_D"] == "D_taylor"
    assert p["D_taylor"] == pytest.approx(taylor(0.2, 1.0)[0])
    with pytest.raises(ConfigError) as e:
        load(ROOT / "configs" / "shear_drop.yaml", overrides=["eos.sound_speed=2*x"])
    assert e.value.key == "eos.sound_speed" and "coordinate" in str(e.value)


def test_restart_truncation_keeps_the_checkpoint_row_whose_printed_time_rounds_up(tmp_path):
    # the CSV holds t with 10 significant digits: the checkpoint step's row can read later than
    # the checkpoint's t (here by 3e-11 relative) and must survive; later rows must go
    from psph.diagnostics.bubbles import _append, _truncate_after

    t4 = 0.0065551547328  # printed as 0.006555154733
    p = tmp_path / "rows.csv"
    _append(p, ["step", "t", "D"], [[3, 0.0049163363, 0.1], [4, t4, 0.2], [5, 0.0081939811, 0.3]])
    _truncate_after(p, t4, 4)
    assert [r["step"] for r in csv.DictReader(open(p))] == ["3", "4"]
    q = tmp_path / "no_step.csv"  # no step column: by time, with a tolerance above the rounding
    _append(q, ["t", "V"], [[0.0049163363, 1.0], [t4, 2.0], [0.0081939811, 3.0]])
    _truncate_after(q, t4)
    assert [r["V"] for r in csv.DictReader(open(q))] == ["1", "2"]


def test_a_restart_continues_a_drops_csv_with_the_older_columns(tmp_path):
    """A run begun before the front / rear columns existed, restarted by this
    version: the file goes on with its own columns (one table, readable)."""
    cfg = ROOT / "configs" / "shear_drop2d.yaml"
    sets = ["diagnostics.drop.every=1e-9", "params.N=8"]
    rows = _run(cfg, tmp_path, 3, sets)
    assert float(rows[0]["front"]) == pytest.approx(1.0, abs=0.125) and float(rows[0]["rear"]) > 0.8
    path = tmp_path / "out" / "drops.csv"
    lines = path.read_text().splitlines()
    old = [",".join(line.split(",")[:-2]) for line in lines]  # as an older version wrote it
    path.write_text("\n".join(old) + "\n")
    rows2 = _run(cfg, tmp_path, 5, sets, restart="latest")
    assert len(rows2) == 6 and "front" not in rows2[0]
    assert all(len(r) == len(rows2[0]) and None not in r.values() for r in rows2)
