"""scripts/shear_drop_surface.py: the drop's D from its particles' second moments, from
the colour on a grid and from the fitted interface, on a lattice ellipsoid of known axes
and tilt (the shapes the script reads off a shear drop's snapshots)."""
from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import h5py
import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location("shear_drop_surface", ROOT / "scripts" / "shear_drop_surface.py")
sds = importlib.util.module_from_spec(spec)
spec.loader.exec_module(sds)

L, B, W, TILT = 1.2, 0.85, 1.0, 30.0  # semi-axes (flow-gradient plane: L, B; vorticity: W), degrees


def _run(tmp_path, N=20, stray=0):
    """A run folder with one snapshot: a lattice at spacing 2/N, the drop phase inside the
    tilted ellipsoid, `stray` drop particles moved 2.5 radii out into the matrix."""
    run = tmp_path / "run"
    run.mkdir()
    dx = 2.0 / N
    lo, hi = np.array([0.0, -3.0, 0.0]), np.array([6.0, 3.0, 4.0])
    g = [np.arange(lo[k] + dx / 2, hi[k], dx) for k in range(3)]
    x = np.stack(np.meshgrid(*g, indexing="ij"), axis=-1).reshape(-1, 3)
    c = np.array([3.0, 0.0, 2.0])
    th = math.radians(TILT)
    R = np.array([[math.cos(th), -math.sin(th), 0.0], [math.sin(th), math.cos(th), 0.0], [0.0, 0.0, 1.0]])
    q = (x - c) @ R  # coordinates along the drop's axes
    inside = (q[:, 0] / L) ** 2 + (q[:, 1] / B) ** 2 + (q[:, 2] / W) ** 2 < 1.0
    phase = inside.astype(np.int8)
    if stray:
        far = np.nonzero(~inside & (np.abs(x[:, 0] - c[0] - 2.5) < dx) & (np.abs(x[:, 1] - 1.0) < 0.5))[0]
        far = far[np.argsort(np.abs(x[far, 2] - c[2]))][:stray]  # a clump downstream, 2.5 a off
        phase[far] = 1
    cfg = {"params": {"a": 1.0, "G": 1.0, "N": N},
           "domain": {"lo": lo.tolist(), "hi": hi.tolist(), "periodic": [True, False, True]},
           "phases": {"matrix": {}, "drop": {}}, "interface": {"liquid": "drop"}}
    (run / "config.resolved.yaml").write_text(yaml.safe_dump(cfg))
    with h5py.File(run / "snap_00000.h5", "w") as f:
        f["x"] = x
        f["v"] = np.zeros_like(x)
        f["rho"] = np.ones(len(x))
        f["kind"] = np.zeros(len(x), np.int8)
        f["phase"] = phase
        f.attrs["time"] = 1.5
    return run, cfg


def test_every_measure_finds_the_ellipsoid(tmp_path):
    run, cfg = _run(tmp_path)
    r = sds.analyse(run / "snap_00000.h5", cfg)
    D = (L - B) / (L + B)
    assert r["t"] == 1.5 and r["largest_fraction"] == 1.0
    for key, tol in (("D_mom", 0.02), ("D_big", 0.02), ("D_grid", 0.03), ("D_srf", 0.04)):
        assert abs(r[key] / D - 1) < tol, (key, r[key], D)
    for key in ("ang_mom", "ang_grid", "ang_srf"):
        assert abs(r[key] - TILT) < 1.0, (key, r[key])
    assert abs(r["L_srf"] / L - 1) < 0.03 and abs(r["B_srf"] / B - 1) < 0.03 and abs(r["W_srf"] / W - 1) < 0.03
    assert r["drop_out"] == 0 and r["matrix_in"] == 0 and r["un_rms"] == 0.0


def test_stray_drop_particles_raise_the_moments_and_not_the_shape(tmp_path):
    """Why the script exists: a few drop particles (1 %) carried off into the matrix move the
    all-particle moments (drops.csv's D), not the largest piece's nor the interface's."""
    run, cfg = _run(tmp_path, stray=40)
    r = sds.analyse(run / "snap_00000.h5", cfg)
    D = (L - B) / (L + B)
    assert r["largest_fraction"] < 1.0
    assert r["D_mom"] / D - 1 > 0.05, r["D_mom"]
    assert abs(r["D_big"] / D - 1) < 0.02 and abs(r["D_grid"] / D - 1) < 0.03, r
    assert r["drop_out"] >= 40


def test_ellipsoid_area_against_closed_forms():
    assert abs(sds.ellipsoid_area(1.0, 1.0, 1.0) / (4 * math.pi) - 1) < 1e-12
    a, c = 2.0, 1.0  # prolate spheroid (a, c, c): 2 pi c^2 (1 + a/(c e) asin e), e^2 = 1 - c^2/a^2
    e = math.sqrt(1 - c * c / (a * a))
    assert abs(sds.ellipsoid_area(a, c, c) / (2 * math.pi * c * c * (1 + a / (c * e) * math.asin(e))) - 1) < 1e-12


def _stretched_scene(tmp_path, N, delta, tilt=35.0):
    """The shear drop scene's lattice at N per diameter, its fluid stretched about the drop's
    centre by the volume-preserving (1 + delta, 1/(1 + delta), 1) along axes tilted by `tilt`."""
    from psph.config import dump, load
    from psph.parallel.comm import serial
    from psph.simulation import Simulation

    run = tmp_path / f"N{N}"
    run.mkdir()
    cfg = load(str(ROOT / "configs" / "shear_drop.yaml"), [f"params.N={N}"])
    (run / "config.resolved.yaml").write_text(dump(cfg))
    P = Simulation(cfg, serial()).P
    x = P.real("x").copy()
    fl = P.real("kind") == 0
    c = np.array([3.0, 0.0, 2.0])
    th = math.radians(tilt)
    R = np.array([[math.cos(th), -math.sin(th), 0.0], [math.sin(th), math.cos(th), 0.0], [0.0, 0.0, 1.0]])
    F = R @ np.diag([1 + delta, 1 / (1 + delta), 1.0]) @ R.T
    x[fl] = c + (x[fl] - c) @ F.T
    return run, P.real("gid").copy(), x


def test_capillary_stiffness_is_a_restoring_force_that_converges_with_resolution(tmp_path):
    """--stiffness: on a stretched lattice drop the capillary force's power on the strain
    that stretches it further opposes it (K > 0) with the sharp interface's magnitude to a
    lattice error (session 15: 0.90 at N = 10 for a drop cut from the lattice), and comes
    closer to it at the finer spacing."""
    K = {}
    for N in (6, 10):
        run, gid, x = _stretched_scene(tmp_path, N, 0.1)
        K[N] = sds.CapillaryStiffness(run)(gid, x)
    assert 0.6 < K[6] < K[10] < 1.1, K


def test_the_stiffness_of_another_force_on_the_same_arrangement(tmp_path):
    """--stiffness-set: the same stretched particles measured with a wider kernel (h 1.5 ->
    2.2 dx, whose walls would need more layers: they keep the run's) restore more softly, the
    kernel's smoothing of the deformation growing as h^2 (session 47), and the two-width
    curvature at 1.5 / 2.2 dx removes that smoothing (sessions 47-48: K within a few per cent
    of 1 on the lattice at N = 12; here N = 10, the scene's cubic spline)."""
    run, gid, x = _stretched_scene(tmp_path, 10, 0.1)
    own = sds.CapillaryStiffness(run)(gid, x)
    wide = sds.CapillaryStiffness(run, ["resolution.h_factor=2.2"])(gid, x)
    cur = ["interface.form=curvature", "resolution.kernel=quintic_spline", "resolution.h_factor=1.8"]
    one = sds.CapillaryStiffness(run, cur)(gid, x)
    two = sds.CapillaryStiffness(run, cur + ["interface.curvature_widths=[1.5,2.2]"])(gid, x)
    assert wide < own - 0.03, (own, wide)
    assert abs(two - 1.0) < abs(one - 1.0) - 0.03, (one, two)
