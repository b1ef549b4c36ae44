"""The two viscous forms at a viscosity jump (psph/physics/momentum.py).

A periodic 2D box, two fluids of viscosity mu_a (x < 1/2) and mu_b (x > 1/2),
a shear flow v = (sin(2 pi y), 0) across the interface x = 1/2.  In the
continuum div(mu (grad v + grad v^T)) has there a y force per unit interface
length [mu] d(v_x)/dy: the tangential traction mu (dv_x/dy + dv_y/dx) must be
continuous.  The Morris form, div(mu grad v), has none; the full form has it.
Per lattice row, the y force of the particles near the interface summed,
sum_i V_i rho_i a_y,i, is [mu] 2 pi cos(2 pi y) dx in the full form and 0 in
Morris's (measured at N = 40, Wendland C2, h = 1.3 dx: 0.949 of it with the
full form, 6e-12 of it with Morris's; the uniform fluid's viscous
acceleration is 0.951 of mu/rho lap v in both: the lattice's moment error).
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from mpi4py import MPI

from psph.config import validate
from psph.parallel.comm import Comm
from psph.simulation import Simulation

MU_A, MU_B = 0.01, 0.03
N = 40


def _accelerations(form):
    raw = {
        "name": "jump", "dim": 2,
        "domain": {"lo": [0.0, 0.0], "hi": [1.0, 1.0], "periodic": [True, True]},
        "resolution": {"dx": 1.0 / N, "h_factor": 1.3, "kernel": "wendland_c2"},
        "phases": {"a": {"rho0": 1.0, "mu": MU_A}, "b": {"rho0": 1.0, "mu": MU_B}},
        "eos": {"sound_speed": 10.0},
        "viscosity": {"form": form},
        "fluid": [{"shape": {"box": {"lo": [0.5, 0.0], "hi": [1.0, 1.0]}}, "phase": "b",
                   "velocity": ["sin(2*pi*y)", "0"]},
                  {"shape": {"all": True}, "phase": "a", "velocity": ["sin(2*pi*y)", "0"]}],
        "time": {"end": 1.0},
    }
    sim = Simulation(validate(raw, source="<test viscous form>"), Comm(MPI.COMM_SELF))
    P, solver, m = sim.P, sim.solver, sim.model
    solver.prepare(P)
    a = np.zeros((P.n_real, m.dim))
    solver.evaluate(P, a, None)
    P.clear_ghosts()
    return P, m, a


@pytest.mark.parametrize("form", ["morris", "full"])
def test_tangential_traction_at_a_viscosity_jump(form):
    P, m, a = _accelerations(form)
    x = P.real("x")
    w = P.real("m")  # V rho: the force of each particle is m a
    dx = m.dx
    band = np.abs(x[:, 0] - 0.5) < 3 * m.h  # the interface at x = 1/2, not the one at x = 0
    rows = np.round((x[:, 1] / dx) - 0.5).astype(int)
    force = np.bincount(rows[band], weights=(w * a[:, 1])[band], minlength=N)
    y = (np.arange(N) + 0.5) * dx
    expected = (MU_B - MU_A) * 2 * math.pi * np.cos(2 * math.pi * y) * dx
    amp = np.abs(expected).max()
    if form == "full":
        assert np.abs(force - expected).max() < 0.1 * amp
    else:
        assert np.abs(force).max() < 0.05 * amp


def test_forms_agree_in_one_fluid():
    """Away from the jump (uniform viscosity, divergence-free flow) the two forms
    give the same viscous acceleration mu/rho lap v to the discretisation error."""
    Pm, m, am = _accelerations("morris")
    _, _, af = _accelerations("full")
    x = Pm.real("x")
    bulk = (np.abs(x[:, 0] - 0.25) < 0.1) | (np.abs(x[:, 0] - 0.75) < 0.1)
    nu = np.where(x[:, 0] < 0.5, MU_A, MU_B)
    exact = -nu * (2 * math.pi) ** 2 * np.sin(2 * math.pi * x[:, 1])
    scale = np.abs(exact[bulk]).max()
    assert np.abs(am[bulk, 0] - exact[bulk]).max() < 0.08 * scale  # (measured 0.049)
    assert np.abs(af[bulk, 0] - am[bulk, 0]).max() < 0.01 * scale  # the lattice factor (measured 0.0006)
    assert np.abs(af[bulk, 1]).max() < 1e-9 * scale


def test_auto_form_choice():
    """viscosity.form auto: full only where the viscosities differ and the densities
    are within a factor 10 (docs/model.md: at 1000:1 Morris's damps the gas's noise)."""
    from psph.model import _full_viscous_form

    assert _full_viscous_form("auto", [1.0, 0.25], [1.0, 1.0])
    assert not _full_viscous_form("auto", [1.0, 1.0], [1.0, 1.0])
    assert not _full_viscous_form("auto", [1.0e-3, 1.8e-5], [1000.0, 1.0])
    assert not _full_viscous_form("auto", [1.0e-3], [1000.0])
    assert _full_viscous_form("full", [1.0, 1.0], [1.0, 1.0])
    assert not _full_viscous_form("morris", [1.0, 0.25], [1.0, 1.0])
    _, m, _ = _accelerations("auto")  # the test scene: equal densities, mu 0.01 / 0.03
    assert m.viscous_full_factor == pytest.approx(4.818, abs=1e-3)


def test_per_particle_factor_follows_the_particle_arrangement():
    """Off the lattice (positions jittered by up to 0.3 dx) the particles' own moment
    ratios replace the lattice value (they fall towards the continuum d + 2 = 4),
    and the full form keeps Morris's viscosity in one fluid: the projection of the
    viscous acceleration on mu/rho lap v is the same for both (measured 0.8936 and
    0.8927; with the lattice factor for every particle the full form would be ~11 %
    more viscous here)."""
    raw = {
        "name": "jitter", "dim": 2,
        "domain": {"lo": [0.0, 0.0], "hi": [1.0, 1.0], "periodic": [True, True]},
        "resolution": {"dx": 1.0 / N, "h_factor": 1.3, "kernel": "wendland_c2"},
        "phases": {"a": {"rho0": 1.0, "mu": MU_A}},
        "eos": {"sound_speed": 10.0},
        "fluid": [{"shape": {"all": True}, "phase": "a"}],
        "time": {"end": 1.0},
    }

    def viscous(form):
        sim = Simulation(validate({**raw, "viscosity": {"form": form}}, source="<test>"), Comm(MPI.COMM_SELF))
        P, solver, m = sim.P, sim.solver, sim.model
        x = P.real("x")
        x += np.random.default_rng(7).uniform(-0.3, 0.3, size=x.shape) * m.dx
        x %= 1.0
        acc = []
        for amp in (1.0, 0.0):  # with and without the flow: the difference is the viscous part
            P.real("v")[:, 0] = amp * np.sin(2 * math.pi * x[:, 1])
            solver.prepare(P)
            a = np.zeros((P.n_real, m.dim))
            solver.evaluate(P, a, None)
            P.clear_ghosts()
            acc.append(a)
        kv = P.real("kv").copy() if P.has("kv") else None
        return acc[0] - acc[1], x.copy(), kv, m.viscous_full_factor

    am, x, _, _ = viscous("morris")
    af, _, kv, k_lattice = viscous("full")
    exact = -MU_A * (2 * math.pi) ** 2 * np.sin(2 * math.pi * x[:, 1])
    proj = lambda a: float(np.sum(a[:, 0] * exact) / np.sum(exact * exact))  # noqa: E731
    assert 4.0 < kv.mean() < k_lattice - 0.3  # measured 4.33 against 4.82
    assert abs(proj(af) - proj(am)) < 0.01
    assert 0.8 < proj(am) < 1.0  # (the disordered sums' own error: 0.89)


def test_restart_hash_unchanged_where_morris_still_runs():
    """viscosity.form joined the physics hash of checkpoints only where it resolves
    to the full form: a checkpoint written before the key existed (Morris's form)
    still restarts a scene that runs Morris's form now."""
    import copy

    from psph.config import load
    from psph.run import physics_hash

    root = __import__("pathlib").Path(__file__).resolve().parents[2]
    for name, lam, same in (("poiseuille_drop.yaml", "1.0", True), ("poiseuille_drop.yaml", "0.25", False),
                            ("bubble.yaml", None, True)):
        cfg = load(root / "configs" / name, overrides=[f"params.lam={lam}"] if lam else [])
        old = copy.deepcopy(cfg)
        del old["viscosity"]["form"]  # as the resolved config of an earlier version
        assert (physics_hash(cfg) == physics_hash(old)) is same, (name, lam)


def test_the_artificial_stress_key_keeps_earlier_checkpoints_restartable():
    """interface.artificial_stress (session 14) enters the physics hash only when on: a
    checkpoint written before the key existed still restarts a scene that leaves it off."""
    import copy

    from psph.config import load
    from psph.run import physics_hash

    root = __import__("pathlib").Path(__file__).resolve().parents[2]
    cfg = load(root / "configs" / "bubble.yaml")
    old = copy.deepcopy(cfg)
    del old["interface"]["artificial_stress"]  # as the resolved config of an earlier version
    assert physics_hash(cfg) == physics_hash(old)
    on = load(root / "configs" / "bubble.yaml", overrides=["interface.artificial_stress=0.3"])
    assert physics_hash(on) != physics_hash(old)


def test_the_normal_smoothing_key_keeps_earlier_checkpoints_restartable_and_is_refused_where_it_does_not_act():
    """interface.normal_smoothing (session 16) enters the physics hash only when on; it acts
    on the csf stress form only, and says so elsewhere."""
    import copy

    from psph.config import ConfigError, load
    from psph.run import physics_hash

    root = __import__("pathlib").Path(__file__).resolve().parents[2]
    cfg = load(root / "configs" / "shear_drop.yaml")
    assert cfg["interface"]["model"] == "csf" and cfg["interface"]["form"] == "stress"
    old = copy.deepcopy(cfg)
    del old["interface"]["normal_smoothing"]
    assert physics_hash(cfg) == physics_hash(old)
    on = load(root / "configs" / "shear_drop.yaml", overrides=["interface.normal_smoothing=true"])
    assert physics_hash(on) != physics_hash(old)
    for over in (["interface.form=curvature"], ["interface.model=diffuse"]):
        with pytest.raises(ConfigError, match="normal_smoothing"):
            load(root / "configs" / "shear_drop.yaml", overrides=over + ["interface.normal_smoothing=true"])
