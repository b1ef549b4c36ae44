"""Single-phase validation at CI size (full sweeps: docs/validation.md)."""
import pytest

from psph.parallel.comm import Comm
from psph.validate.cases import run_case


@pytest.fixture(scope="module")
def comm():
    from mpi4py import MPI

    return Comm(MPI.COMM_SELF)


def test_poiseuille_converges(comm):
    opts = {"end": 1.0, "h_factor": 2.0}
    coarse = run_case("poiseuille", 10, comm, opts)["metrics"]["l2_error"]
    fine = run_case("poiseuille", 20, comm, opts)["metrics"]["l2_error"]
    # measured: 0.037 and 0.0096 (0.0037 at N = 40, the 1 % target)
    assert fine < 0.6 * coarse
    assert fine < 0.012


def test_couette(comm):
    r = run_case("couette", 20, comm, {"end": 1.0, "h_factor": 2.0})
    # measured 9.0e-4 (4.0e-4 at N = 40)
    assert r["metrics"]["l2_error"] < 2e-3
    assert r["particles"] == 20 * 8 + 2 * 4 * 8  # fluid + 4 wall layers on each plate


def test_result_json_form(comm):
    r = run_case("couette", 10, comm, {"end": 0.05, "h_factor": 2.0})
    for key in ("case", "model", "resolution", "particles", "steps", "wall_time_s",
                "particle_steps_per_s", "metrics", "reference"):
        assert key in r
    assert r["steps"] > 0 and r["particle_steps_per_s"] > 0


def test_hydrostatic_tank_20000_steps(comm):
    r = run_case("hydrostatic", 10, comm, {"steps": 20000})
    m = r["metrics"]
    assert r["steps"] == 20000
    # measured 0.0149 (0.0081 at N = 20): the target is 2 % of rho g H
    assert m["pressure_error"] < 0.02, m
    assert m["wall_crossings"] == 0
