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
    # measured at N = 16, t = 0.6 (p_b = sigma / h), with the default smoothed colour
    # (session 19): laplace_error 0.026 (jump averaged over t > 0.3; the instantaneous
    # jump still rings, so the mean over 6 acoustic periods is good to ~5 %; 0.003 at
    # N = 40, t = 1; the sharp colour: 0.003 here, 0.018 at N = 40), spurious_ca 7.3e-4
    # (max 1.7e-3 over t > 0.3; the sharp colour 3.0e-3), radius_error 0.018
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


def test_colour_smoothing_quietens_the_interface_layer(drop, comm):
    """interface.colour_smoothing (default 1, session 19): the normal from the Shepard-
    smoothed colour spreads the capillary stress over about twice the particle rows, and
    the interface layer's jitter, the static drop's spurious current, falls (measured at
    N = 16, t = 0.6: mu max|u| / sigma 7.3e-4 against 3.0e-3 with the sharp colour; at
    N = 40, t = 1: 4.3e-4 against 1.9e-3, Laplace error 0.31 % against 1.79 %)."""
    sharp = run_case("static_drop", 16, comm, {"end": 0.6, "colour_smoothing": 0})["metrics"]
    m = drop["metrics"]
    assert m["spurious_ca"] < 0.5 * sharp["spurious_ca"], (m["spurious_ca"], sharp["spurious_ca"])
    assert m["spurious_ca_max_late"] < 0.75 * sharp["spurious_ca_max_late"]
    assert m["spurious_ca"] < 1.5e-3, m
    assert sharp["laplace_error"] < 0.08 and sharp["momentum_abs_max"] < 1e-12


def test_smoothed_colour_is_the_shepard_mean_and_is_only_there_when_asked(comm):
    sim = Simulation(validate(_drop_cfg()), comm)
    assert sim.model.colour_smoothing == 1 and sim.P.has("cc")
    names = _refreshed_fields(sim)
    assert "cc" in names
    P, S = sim.P, sim.solver
    n = P.n_real
    C, cc = P.real("C"), P.arrays["cc"][:n]
    assert np.all(cc >= -1e-15) and np.all(cc <= 1 + 1e-15)
    # one pass by hand, from the list and the kernel values of the last evaluation
    off, nbr, w = S.offsets, S.nbr, S._wbuf
    kind, vol, Call = P.arrays["kind"], P.arrays["vol"], P.arrays["C"]
    for i in range(0, n, 7):
        js = nbr[off[i]:off[i + 1]]
        wk = w[off[i]:off[i + 1]]
        keep = kind[js] == 0
        num = vol[i] * S.w0 * C[i] + (vol[js] * wk * Call[js])[keep].sum()
        den = vol[i] * S.w0 + (vol[js] * wk)[keep].sum()
        assert cc[i] == pytest.approx(num / den, rel=1e-12, abs=1e-15)
        if np.all(Call[js][keep] == C[i]):
            assert cc[i] == pytest.approx(C[i], abs=1e-14)  # bulk: the sharp colour
    raw = _drop_cfg(colour_smoothing=0)
    sim0 = Simulation(validate(raw), comm)
    assert sim0.model.colour_smoothing == 0 and not sim0.P.has("cc")
    assert "cc" not in _refreshed_fields(sim0)


def test_colour_smoothing_is_hashed_where_it_acts():
    """A csf checkpoint of an earlier version (sharp colour, no key) is refused by the new
    default and restarts with colour_smoothing: 0; the diffuse model ignores the key."""
    from psph.run import physics_hash

    cfg = validate(_drop_cfg())
    old = copy.deepcopy(cfg)
    del old["interface"]["colour_smoothing"]
    assert physics_hash(cfg) != physics_hash(old)
    off = validate(_drop_cfg(colour_smoothing=0))
    assert physics_hash(off) == physics_hash(old)
    raw = CASES["static_drop"].build(10, {"end": 0.01, "model": "diffuse"})
    di = validate(raw)
    di_old = copy.deepcopy(di)
    del di_old["interface"]["colour_smoothing"]
    assert physics_hash(di) == physics_hash(di_old)
    assert build_model(di).colour_smoothing == 0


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
