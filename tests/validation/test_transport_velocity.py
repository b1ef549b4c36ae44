"""Transport-velocity formulation (psph/physics/transport.py, eos.transport_velocity).

CI size: a few evaluations on small lattices and a short Taylor-Green run
(~15 s with numba compilation)."""
from __future__ import annotations

import numpy as np
import pytest

from psph.config import ConfigError, validate
from psph.parallel.comm import Comm
from psph.physics import transport
from psph.simulation import Simulation
from psph.validate.cases import CASES


def _comm() -> Comm:
    from mpi4py import MPI

    return Comm(MPI.COMM_SELF)


def _tg(N=16, **opts):
    raw = CASES["taylor_green"].build(N, {"shifting": False, "density": "summation", "tvf": True, **opts})
    return raw


def _sim(raw) -> Simulation:
    return Simulation(validate(raw, source="<test tvf>"), _comm())


def _background(sim: Simulation) -> np.ndarray:
    """a_b of the real particles from the current state (no time step)."""
    P, solver, m = sim.P, sim.solver, sim.model
    solver.prepare(P)
    a = np.zeros((P.n_real, m.dim))
    ab = np.zeros((P.n_real, m.dim))
    solver.evaluate(P, a, None, None, ab)
    P.clear_ghosts()
    return ab


def test_background_pressure_leaves_the_eos():
    m = _sim(_tg()).model
    assert m.p_background == 0.0
    assert m.p_transport == pytest.approx(1.0 * 10.0 ** 2)  # background_pressure 0: rho0 c0^2
    raw = _tg(background_pressure=7.0)
    assert _sim(raw).model.p_transport == 7.0
    raw["eos"]["transport_velocity"] = False
    m = _sim(raw).model
    assert (m.p_background, m.p_transport) == (7.0, 0.0)


def test_needs_summation_density():
    raw = _tg()
    raw["density"]["method"] = "continuity"
    with pytest.raises(ConfigError, match="eos.transport_velocity.*summation"):
        validate(raw)


def test_zero_on_a_periodic_lattice_and_restoring():
    sim = _sim(_tg())
    m = sim.model
    ab = _background(sim)
    scale = m.p_transport / (1.0 * m.h)  # p_b / (rho h): the size of a_b for an O(1) disorder
    assert np.abs(ab).max() <= 1e-10 * scale
    x = sim.P.real("x")
    i = int(np.argmin(((x - 0.5) ** 2).sum(axis=1)))
    x[i, 0] += 0.2 * m.dx
    ab = _background(sim)
    # the displaced particle is pushed back towards its site (and not sideways)
    assert ab[i, 0] < -1e-3 * scale and abs(ab[i, 1]) <= 1e-10 * scale


def test_pairwise_terms_conserve_momentum():
    """Both sums are antisymmetric in (i, j): sum_i m_i a_i = 0 over a closed set."""
    from psph.kernels.neighbours import build_neighbour_list
    from psph.kernels.smoothing import get_kernel, pair_wf

    rng = np.random.default_rng(3)
    n, dim, h = 300, 2, 0.06
    x = rng.random((n, dim))
    kid = get_kernel("wendland_c2").kid
    off, nbr = build_neighbour_list(x, n, n, 2.0 * h)
    _, f = pair_wf(kid, dim, h, x, off, nbr, n)
    kind = np.zeros(n, np.int8)
    m = rng.uniform(0.5, 2.0, n)
    rho = rng.uniform(0.9, 1.1, n)
    vol = m / rho
    ab = np.empty((n, dim))
    transport.background_acceleration(n, off, nbr, f, x, kind, m, vol, 3.0, dim, ab)
    scale = np.abs(m[:, None] * ab).sum()
    assert np.abs((m[:, None] * ab).sum(axis=0)).max() <= 1e-12 * scale
    v = rng.normal(size=(n, dim))
    dvt = rng.normal(size=(n, dim))
    a = np.zeros((n, dim))
    transport.offset_stress_force(n, off, nbr, f, x, v, dvt, kind, m, rho, vol, dim, a)
    scale = np.abs(m[:, None] * a).sum()
    assert scale > 0 and np.abs((m[:, None] * a).sum(axis=0)).max() <= 1e-12 * scale


def test_disordered_fluid_at_rest_is_regularised():
    """A periodic fluid at rest with randomly displaced particles: with the
    formulation the number-density spread after 0.1 s is well below the
    unregularised run's (the background pressure acts through the advection
    only), and the spurious speed too."""
    def run(tvf: bool):
        raw = _tg(24, end=0.1)
        raw["fluid"][0]["velocity"] = ["0", "0"]
        raw["fluid"][0]["pressure"] = "0"
        raw["eos"]["transport_velocity"] = tvf
        raw["eos"]["background_pressure"] = 0.0
        sim = _sim(raw)
        x = sim.P.real("x")
        x += np.random.default_rng(1).uniform(-0.15, 0.15, x.shape) * sim.model.dx
        while sim.t < 0.1 * (1 - 1e-12):
            sim.advance(0.1)
        v = sim.P.real("v")
        return float(sim.P.real("rho").std()), float(np.sqrt((v ** 2).sum(axis=1)).max())

    spread_tvf, vmax_tvf = run(True)
    spread_plain, vmax_plain = run(False)
    assert spread_tvf < 0.6 * spread_plain
    assert vmax_tvf < 0.6 * vmax_plain
