"""scripts/relaxing_drop_flow.py: its FFT Stokes flow of a drop's n = 2 capillary force in a
periodic box agrees with the independent Fourier sum of scripts/periodic_stokes_mode2.py (the
analytic transform of the shell), and its comparison of a snapshot reads the drop's shape,
axis and flow back."""
import importlib.util
from pathlib import Path

import h5py
import numpy as np
import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]


def _load(name):
    spec = importlib.util.spec_from_file_location(name, ROOT / "scripts" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


flow = _load("relaxing_drop_flow")
fsum = _load("periodic_stokes_mode2")


def _pole_speed(dim, L, M, widths):
    """The grid solution's interface speed at the pole over the unbounded one, Richardson to w -> 0."""
    vals = []
    for w in widths:
        u, dxg = flow.stokes_grid(dim, L, M, 1.0, 1.0, w, 1.0)
        rel = np.zeros((1, dim))
        rel[0, 0] = 1.0
        vals.append(flow.interpolate(u, dxg, rel)[0, 0] / (12 / 105 if dim == 3 else 1 / 6))
    (w1, w2), (v1, v2) = widths[-2:], vals[-2:]
    return v2 + (v2 - v1) * w2 ** 2 / (w1 ** 2 - w2 ** 2)


@pytest.mark.parametrize("dim,L,M,widths", [(2, 8.0, 512, (0.1, 0.05)), (3, 4.0, 128, (0.07, 0.05))])
def test_grid_stokes_flow_matches_the_fourier_sum(dim, L, M, widths):
    # two ways of smoothing the shell (radially here, by a dim-D Gaussian there): the same limit
    grid = _pole_speed(dim, L, M, widths)
    ref = fsum.extrapolated(dim, L, [0.04, 0.02])[0]
    assert abs(grid / ref - 1) < 2e-3, (grid, ref)


def _snapshot(path, half_speed=0.5):
    # a 2D periodic square with an ellipse along y (D = 0.1) and the box's Stokes flow of it,
    # rotated onto y and scaled by half_speed, as the particles' velocity
    L, dx, A, B, sigma = 8.0, 0.1, 1.1, 0.9, 10.0
    g = (np.arange(int(L / dx)) + 0.5) * dx
    X, Y = np.meshgrid(g, g, indexing="ij")
    x = np.column_stack([X.ravel(), Y.ravel()])
    rel = x - L / 2
    drop = (rel[:, 0] / B) ** 2 + (rel[:, 1] / A) ** 2 < 1
    a = np.sqrt(drop.sum() * dx * dx / np.pi)
    c, e1, _, D = flow.drop_shape(x[drop], 2, dx)
    u, dxg = flow.stokes_grid(2, L, 256, a, -3 * sigma * D / a, 0.05 * a, 1.0)
    rc = x - c
    rot = np.column_stack([rc[:, 1], -rc[:, 0]])   # the frame whose x is the long axis y
    us = flow.interpolate(u, dxg, rot)
    v = half_speed * np.column_stack([-us[:, 1], us[:, 0]])
    cfg = {"dim": 2, "domain": {"lo": [0.0, 0.0], "hi": [L, L], "periodic": [True, True]},
           "resolution": {"dx": dx}, "phases": {"matrix": {"mu": 1.0}, "drop": {"mu": 1.0}},
           "interface": {"sigma": sigma, "liquid": "drop"}}
    with h5py.File(path, "w") as f:
        f["x"] = np.column_stack([x, np.zeros(len(x))])
        f["v"] = np.column_stack([v, np.zeros(len(x))])
        f["phase"] = drop.astype(np.int8)
        f["kind"] = np.zeros(len(x), np.int8)
        f.attrs["config"] = yaml.safe_dump(cfg, sort_keys=False)
        f.attrs["time"] = 0.5
    return D, e1


def test_snapshot_comparison_reads_the_drop_and_its_flow(tmp_path):
    p = tmp_path / "snap.h5"
    D, e1 = _snapshot(p)
    assert abs(abs(e1[1]) - 1) < 1e-6 and 0.09 < D < 0.11
    res = flow.compare(flow.read_snapshot(p), grid=256, width=0.05, linear=True)
    assert abs(res["D"] - D) < 1e-12
    assert abs(res["mode2"]["ratio"] - 0.5) < 0.01
    pole = [r["pole"] for r in res["rows"] if r["r0"] == 0.9][0]
    assert pole["stokes"] < 0 and abs(pole["sph"] / pole["stokes"] - 0.5) < 0.02


def test_refuses_a_viscosity_ratio_and_a_walled_box(tmp_path):
    p = tmp_path / "snap.h5"
    _snapshot(p)
    with h5py.File(p, "a") as f:
        cfg = yaml.safe_load(f.attrs["config"])
        cfg["phases"]["drop"]["mu"] = 2.0
        f.attrs["config"] = yaml.safe_dump(cfg, sort_keys=False)
    assert flow.main([str(p)]) == 2
    with h5py.File(p, "a") as f:
        cfg["phases"]["drop"]["mu"] = 1.0
        cfg["domain"]["periodic"] = [True, False]
        f.attrs["config"] = yaml.safe_dump(cfg, sort_keys=False)
    with pytest.raises(flow.SnapshotError, match="periodic"):
        flow.read_snapshot(p)


@pytest.fixture(scope="module")
def short_run(tmp_path_factory):
    """scripts/relaxing_drop2d.yaml at N = 8 for a few steps, snapshots ~4 steps apart."""
    import subprocess
    import sys

    out = tmp_path_factory.mktemp("relax2d") / "run"
    subprocess.run([sys.executable, "-m", "psph", str(ROOT / "scripts" / "relaxing_drop2d.yaml"),
                    "--set", "params.N=8", "--set", "time.end=0.005", "--set", "output.snapshot_every=0.001",
                    "--out", str(out)], check=True, capture_output=True, cwd=ROOT)
    snaps = sorted(out.glob("snap_*.h5"))
    assert len(snaps) >= 5
    return snaps


def test_moment_rate_is_the_moment_s_change(short_run):
    # the velocities' rate of Q against Q's change between two snapshots (trapezoidal)
    s1, s2 = (flow.read_snapshot(p) for p in short_run[3:5])
    _, _, _, Q1, r1 = flow.moment(s1)
    _, _, _, Q2, r2 = flow.moment(s2)
    assert r1 < 0 and r2 < 0
    assert abs((Q2 - Q1) / (s2["t"] - s1["t"]) / (0.5 * (r1 + r2)) - 1) < 0.05


def test_force_split_on_the_lattice_drop(short_run):
    # at rest on the perfect lattice: no viscous force, a pressure without power on the mode,
    # a capillary force that conserves momentum and drives the mode at a fraction of the sharp
    # force's rate (its stiffness and its spread over the kernel)
    snap = flow.read_snapshot(short_run[0])
    forces = flow.particle_forces(short_run[0])
    assert np.abs(forces["viscous"]).max() == 0.0
    assert forces["capillary"].shape == snap["x"].shape
    dr = flow.drive(snap, forces, grid=256)
    assert dr["net_force"] < 1e-10
    assert abs(dr["pressure"]) < 0.02
    assert 0.4 < dr["drive"] < 1.0
    moving = flow.drive(flow.read_snapshot(short_run[-1]), flow.particle_forces(short_run[-1]), grid=256)
    assert moving["rate"] < 0 and np.isfinite(moving["viscous"])
    assert abs(moving["drive"] / dr["drive"] - 1) < 0.05  # a few steps move the force little


@pytest.mark.parametrize("dim,L,M", [(2, 8.0, 512), (3, 4.0, 128)])
def test_sharp_rate_of_a_near_sphere_is_the_linear_one(dim, L, M):
    # (the tanh-smoothed drop and the Gaussian shell differ at O(width^2): +1.2 % at 0.05 a,
    # +0.3 % at 0.025 a)
    # the shape's own test field and the sharp force's quadrature: -Q / tau_box as D -> 0
    # (the n = 2 shell flow of stokes_grid, itself checked against the Fourier sum above)
    A = 1.01
    B = A ** (-1.0 / (dim - 1))
    w, dxg = flow.moment_test_field(dim, L, M, A, B, 0.025, 1.0)
    sharp = flow.sharp_rate(dim, A, B, w, dxg, 1.0)
    V = np.pi * A * B if dim == 2 else 4 * np.pi / 3 * A * B * B
    Q = V * (A * A - B * B) / 4 if dim == 2 else V * (A * A - B * B) / 5
    eps = Q / np.pi if dim == 2 else 5 * Q / (4 * np.pi)
    f0 = -(3.0 if dim == 2 else 4.0) * eps
    ws, _, fw = flow.stokes_grid(dim, L, M, 1.0, 1.0, 0.025, 1.0, with_force=True)
    linear = float((fw * ws).sum()) * dxg ** dim * f0
    assert sharp < 0 and abs(sharp / linear - 1) < 0.006, (sharp, linear)


@pytest.mark.parametrize("dim,L,M", [(2, 8.0, 512), (3, 4.0, 128)])
def test_spheroid_flow_of_a_near_sphere_is_the_linear_one(dim, L, M):
    # the sharp force of the level-set spheroid against the n = 2 shell of the same Q, at the
    # pole and the equator of the surface: equal as D -> 0; the difference grows as D (the
    # finite deformation's own flow: in 3D the equator's outflow falls by ~3 D)
    def ratios(A):
        B = A ** (-1.0 / (dim - 1))
        u, dxg = flow.spheroid_stokes(dim, L, M, A, B, 0.05, 1.0, 1.0)
        V = np.pi * A * B if dim == 2 else 4 * np.pi / 3 * A * B * B
        Q = V * (A * A - B * B) / 4 if dim == 2 else V * (A * A - B * B) / 5
        eps = Q / np.pi if dim == 2 else 5 * Q / (4 * np.pi)
        ul, _ = flow.stokes_grid(dim, L, M, 1.0, -(3.0 if dim == 2 else 4.0) * eps, 0.05, 1.0)
        pts = np.zeros((2, dim))
        pts[0, 0], pts[1, 1] = A, B   # the pole, the equator
        up, us = flow.interpolate(u, dxg, pts), flow.interpolate(ul, dxg, pts)
        assert up[0, 0] < 0 < up[1, 1]
        return up[0, 0] / us[0, 0] - 1, up[1, 1] / us[1, 1] - 1
    small = ratios(1.002)
    assert max(abs(small[0]), abs(small[1])) < 0.005
    mid, big = ratios(1.01), ratios(1.02)
    assert big[1] < 0 and 1.7 < big[1] / mid[1] < 2.3   # first order in the deformation


def test_sharp_decay_tends_to_the_box_factor_and_falls_with_D():
    # 3D, the 4a cube: -> 0.8367 (the Fourier sum) as D -> 0; the finite deformation slows it
    small = flow.sharp_decay(3, 4.0, 0.005, grid=128, width=0.05)
    assert abs(small / fsum.extrapolated(3, 4.0, [0.04, 0.02])[0] - 1) < 0.015
    assert flow.sharp_decay(3, 4.0, 0.09, grid=128, width=0.05) < 0.92 * small


def test_refuses_a_file_that_is_not_a_snapshot(tmp_path, capsys):
    p = tmp_path / "notes.h5"
    p.write_text("not hdf5")
    assert flow.main([str(p)]) == 2
    assert "not a psph snapshot" in capsys.readouterr().err
