"""Sharp-interface surface tension (interface.model: csf) at CI size.

The full static-drop sweep is in docs/validation.md; here a coarse drop
(16 particles per diameter) checks the Laplace jump, the spurious currents
and momentum conservation, and a single-phase scene checks that nothing of
the model exists when it is off.
"""
import copy
import math

import numpy as np
import pytest

from psph.config import ConfigError, validate
from psph.integrate import time_step
from psph.model import build_model
from psph.parallel.comm import Comm
from psph.simulation import Simulation
from psph.validate.cases import CASES, run_case


@pytest.fixture(scope="module")
def comm():
    from mpi4py import MPI

    return Comm(MPI.COMM_SELF)


@pytest.fixture(scope="module")
def drop(comm):
    return run_case("static_drop", 16, comm, {"end": 0.6})


def test_static_drop_laplace_jump(drop):
    m = drop["metrics"]
    assert drop["model"] == "wcsph+csf-stress"
    # measured at N = 16, t = 0.6 (p_b = sigma / h = 21.3): laplace_error 0.006 (jump
    # averaged over t > 0.3; the instantaneous jump still rings by 12 % rms, so the
    # mean over 6 acoustic periods is good to ~5 %; 0.017 at N = 40, t = 1),
    # spurious_ca 2.9e-3 (it fluctuates: max 8.3e-3 over t > 0.3; 1.8e-3 near the
    # interface), radius_error 0.036 (rms over the interface points; the initial
    # lattice circle already has 0.034 at this spacing)
    assert m["laplace_error"] < 0.08, m
    assert m["pressure_jump"] > 0  # the drop is compressed, not expanded
    assert m["spurious_ca"] < 1e-2, m
    assert m["spurious_ca_max_late"] < 2e-2, m
    assert m["radius_error"] < 0.06, m
    s = drop["series"]
    assert len(s["t"]) == len(s["spurious_ca"]) > 10 and s["t"][-1] == pytest.approx(0.6)


def test_static_drop_conserves_momentum(drop):
    # The stress form is antisymmetric in i, j: total momentum stays at round-off
    # (measured 8.5e-17), against a fluid mass of 1 moving at up to ~0.3 m/s.
    m = drop["metrics"]
    assert m["momentum_abs_max"] < 1e-12, m
    assert m["momentum_rel_max"] < 1e-10, m


def _drop_cfg(N=10, **interface):
    raw = CASES["static_drop"].build(N, {"end": 0.01})
    raw["interface"].update(interface)
    return raw


def test_model_off_allocates_and_sends_nothing(comm):
    """interface.model: none -> no colour field, no csf stage, no extra halo field."""
    raw = _drop_cfg()
    raw["interface"] = {"model": "none"}
    sim = Simulation(validate(raw), comm)
    assert not sim.P.has("C") and not sim.P.has("cn")
    assert sim.solver.refresh_csf == []
    sent = _refreshed_fields(sim)
    assert "cn" not in sent and "C" not in sent
    assert sent <= {"x", "v", "rho", "p", "vol", "vv"}
    assert "csf" not in sim.solver.timers
    assert sim.integrator.last_limit != "capillary"


def test_model_on_refreshes_the_normal_once_per_evaluation(comm):
    sim = Simulation(validate(_drop_cfg()), comm)
    assert sim.P.has("C") and sim.P.has("cn")
    C, ph = sim.P.real("C"), sim.P.real("phase")
    assert np.array_equal(C, (ph == sim.model.liquid).astype(float))
    calls = []
    orig = sim.solver.halo.refresh
    sim.solver.halo.refresh = lambda P, names: (calls.append(tuple(names)), orig(P, names))[1]
    sim.advance(1.0)
    assert calls.count(("cn",)) == 2  # predictor and corrector
    assert "csf" in sim.solver.timers


def _refreshed_fields(sim) -> set:
    names = set()
    orig = sim.solver.halo.refresh
    sim.solver.halo.refresh = lambda P, nm: (names.update(nm), orig(P, nm))[1]
    sim.advance(1.0)
    return names


def test_capillary_time_step_limit():
    raw = _drop_cfg(sigma=1.0)
    m = build_model(validate(raw))
    dt, name = time_step(m, 0.0, 0.0)
    cap = 0.25 * math.sqrt(1.0 * m.h ** 3 / (2 * math.pi * 1.0))
    assert dt <= cap * (1 + 1e-12)
    raw = _drop_cfg(sigma=1e4)
    m = build_model(validate(raw))
    dt, name = time_step(m, 0.0, 0.0)
    assert name == "capillary"
    assert dt == pytest.approx(0.25 * math.sqrt(m.h ** 3 / (2 * math.pi * 1e4)))


@pytest.mark.parametrize("change, key", [
    (lambda r: r["phases"].pop("ambient") and r["fluid"].pop(0), "interface.model"),
    (lambda r: r["interface"].update(liquid="water"), "interface.liquid"),
    (lambda r: r["interface"].update(sigma=0.0), "interface.sigma"),
])
def test_config_errors(change, key):
    raw = copy.deepcopy(_drop_cfg())
    change(raw)
    with pytest.raises(ConfigError) as e:
        validate(raw)
    assert key in str(e.value)


def test_the_cases_quintic_kernel_lets_the_oscillating_drop_ring_at_the_physical_rate(comm):
    """The cases' quintic spline at h = 1.725 dx (session 16): under the background pressure
    the cubic spline's particle lattice is an elastic solid (docs/model.md, "Kernels"), which
    damps the n = 2 mode several times faster than viscosity does (and at N = 40 made it 14 %
    fast); with the quintic the damping is the viscous normal mode's (1.81 / s at nu = 0.01,
    psph/validate/viscous_modes.py).  Measured at N = 20, p_b = sigma / h: quintic (the
    default, c0 29.5) period +3.7 % against the viscous mode, damping 1.84 / s; cubic spline
    at 1.5 dx, c0 = 20 (sessions 1-15): +4.7 %, damping 5.9 / s."""
    quintic = run_case("oscillating_drop", 20, comm, {})["metrics"]
    cubic = run_case("oscillating_drop", 20, comm,
                     {"kernel": "cubic_spline", "h_factor": 1.5, "sound_speed": 20.0})["metrics"]
    physical = quintic["damping_rate_viscous"]
    assert physical == pytest.approx(1.807, rel=0.01)
    assert quintic["fit_residual"] < 0.05, quintic
    assert abs(quintic["damping_rate_fit"] / physical - 1.0) < 0.3, quintic
    assert abs(quintic["period_signed_error_viscous"]) < 0.06, quintic
    assert cubic["damping_rate_fit"] > 2.0 * physical, cubic
