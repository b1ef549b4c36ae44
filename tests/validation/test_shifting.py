"""Particle shifting (psph/physics/shifting.py).

CI size: the Taylor-Green pair at N = 30 (with / without the term, ~30 s) plus
four small checks of the shift itself (~5 s, numba compilation included).
"""
from __future__ import annotations

import numpy as np
import pytest

from psph.config import validate
from psph.parallel.comm import Comm
from psph.physics import shifting
from psph.simulation import Simulation
from psph.validate.cases import CASES, run_case


def _comm() -> Comm:
    from mpi4py import MPI

    return Comm(MPI.COMM_SELF)


def _sim(case: str, N: int, opts: dict, shifting_cfg: dict | None = None) -> Simulation:
    raw = CASES[case].build(N, opts)
    if shifting_cfg is not None:
        raw["shifting"] = shifting_cfg
    return Simulation(validate(raw, source=f"<test {case}>"), _comm())


def _shift_now(sim: Simulation, dt: float = 1e-3, vmax: float = 1.0):
    """The shift the integrator would apply, from the current state (no time step)."""
    P, solver, m = sim.P, sim.solver, sim.model
    solver.prepare(P)
    a = np.zeros((P.n_real, m.dim))
    drho = np.zeros(P.n_real) if m.density_method == "continuity" else None
    solver.evaluate(P, a, drho)
    s = shifting.compute(m, solver.offsets, solver.nbr, P, dt, vmax, *solver.pair_values())
    P.clear_ghosts()
    U = m.shift_velocity if m.shift_velocity is not None else vmax
    D = m.shift_coefficient * m.h * U * dt  # delta r = -D grad C
    return s, D


def test_zero_shift_on_periodic_lattice():
    """Uniform concentration (perfect lattice, fully periodic box): no shift at all."""
    sim = _sim("taylor_green", 16, {"shifting": True})
    assert sim.model.shifting
    s, D = _shift_now(sim)
    h = sim.model.h
    # |delta r| = D |grad C|; grad C vanishes by symmetry up to round-off.
    assert np.abs(s.dr).max() <= 1e-12 * D / h
    assert np.abs(s.dv).max() <= 1e-12
    assert np.abs(s.drho).max() <= 1e-12


def test_shift_restores_a_displaced_particle():
    sim = _sim("taylor_green", 16, {"shifting": True})
    dx = sim.model.dx
    x = sim.P.real("x")
    i = int(np.argmin(((x - 0.5) ** 2).sum(axis=1)))
    x[i, 0] += 0.2 * dx
    s, D = _shift_now(sim)
    # pushed back towards its lattice site, and only it and its neighbours move
    assert s.dr[i, 0] < 0 and abs(s.dr[i, 1]) < 1e-12 * dx
    far = ((x - x[i]) ** 2).sum(axis=1) > (2 * sim.model.h + dx) ** 2
    assert np.abs(s.dr[far]).max() <= 1e-12 * D / sim.model.h


def test_no_shift_normal_to_free_surface():
    """Hydrostatic tank at rest (free top, walls on three sides), perfect lattice."""
    sim = _sim("hydrostatic", 10, {}, {"enabled": True, "velocity_scale": 1.0})
    s, D = _shift_now(sim)
    P = sim.P
    fl = P.real("kind") == 0
    y = P.real("x")[fl, 1]
    dr = s.dr[fl]
    x = P.real("x")[fl, 0]
    h = sim.model.h
    top = y > y.max() - 0.5 * sim.model.dx
    # away from the contact lines (the walls stand above the surface there, the
    # computed normal tilts, and a tangential shift along it remains)
    top &= (x > x.min() + 2 * h) & (x < x.max() - 2 * h)
    assert top.sum() >= 4
    # the surface layer does not move normal to the surface
    assert np.abs(dr[top, 1]).max() <= 1e-12 * D / h
    # next to the walls (full support with the wall particles) and deep inside: no shift
    deep = y < y.max() - 2 * sim.model.h - 0.5 * sim.model.dx
    assert np.abs(dr[deep]).max() <= 1e-9 * D / sim.model.h


def test_conserves_particles_and_mass():
    sim = _sim("taylor_green", 16, {"shifting": True})
    P = sim.P
    gid0 = np.sort(P.real("gid").copy())
    m0 = sim.conserved()["mass"]
    x_start = P.real("x").copy()
    for _ in range(30):
        sim.advance(1.0)
    assert sim.n_global() == gid0.size
    assert np.array_equal(np.sort(P.real("gid")), gid0)
    assert sim.conserved()["mass"] == pytest.approx(m0, rel=1e-14)
    x = P.real("x")
    assert ((x >= 0.0) & (x <= 1.0)).all()
    moved = np.abs(x - x_start).max()
    assert moved > 0.0


@pytest.fixture(scope="module")
def tg30():
    comm = _comm()
    with_term = run_case("taylor_green", 30, comm, {})
    without = run_case("taylor_green", 30, comm, {"shifting": False})
    return with_term["metrics"], without["metrics"]


def test_taylor_green_decay_with_shifting(tg30):
    """Same scene (continuity density + delta-SPH, Wendland C2, h = 2 dx), shifting on / off."""
    on, off = tg30
    # measured at N = 30, T = 1, fit over [0.05, 1] (1 rank):
    #   with shifting    decay_rate_error 0.046, l1_error 0.039
    #   without          decay_rate_error 1.25,  l1_error 0.69
    assert on["decay_rate_error"] < 0.08
    assert off["decay_rate_error"] > 0.6
    assert on["decay_rate_error"] < 0.1 * off["decay_rate_error"]
    assert on["l1_error"] < 0.08
    assert on["l1_error"] < 0.2 * off["l1_error"]


@pytest.mark.parametrize("model", ["csf", "diffuse"])
def test_no_shift_across_a_two_phase_interface(model):
    """A jittered drop lattice: next to the other phase only the tangential part
    of the shift remains (interface_tangential, on by default with an interface
    model); with it off the same particles move across the interface."""
    rng = np.random.default_rng(3)

    def shifted(tangential):
        cfg = {"enabled": True, "velocity_scale": 1.0}
        if tangential is not None:
            cfg["interface_tangential"] = tangential
        sim = _sim("static_drop", 16, {"model": model}, cfg)
        x = sim.P.real("x")
        x += rng.uniform(-0.1, 0.1, size=x.shape) * sim.model.dx  # the same jitter for both
        return sim, _shift_now(sim)[0]

    state = rng.bit_generator.state
    sim, s = shifted(None)
    assert sim.model.shift_interface_tangential
    rng.bit_generator.state = state
    _, s_off = shifted(False)
    P, h = sim.P, sim.model.h
    x, ph = P.real("x"), P.real("phase")
    drop = ph == sim.model.phase_names.index("drop")
    # the interface normal at each particle next to the other phase: the other
    # phase's side, radial for the circle of radius 0.25 around (0.5, 0.5)
    r = x - 0.5
    rad = np.hypot(r[:, 0], r[:, 1])
    near = np.abs(rad - 0.25) < 0.5 * sim.model.dx  # the layers on either side of the circle
    n = r / rad[:, None]
    dn = np.abs((s.dr * n).sum(axis=1))
    dt = np.abs(s.dr[:, 0] * n[:, 1] - s.dr[:, 1] * n[:, 0])
    dn_off = np.abs((s_off.dr * n).sum(axis=1))
    assert near.sum() > 20 and drop.sum() > 100
    # the normal part is removed (up to the discrete normal's tilt from the
    # radial one) while the tangential part stays
    assert np.median(dn[near]) < 0.2 * np.median(dn_off[near])
    assert np.median(dt[near]) > 0.5 * np.median(dn_off[near])
    # far from the interface the two agree
    far = np.abs(rad - 0.25) > 2 * h + sim.model.dx
    assert np.allclose(s.dr[far], s_off.dr[far], rtol=0, atol=1e-14)
