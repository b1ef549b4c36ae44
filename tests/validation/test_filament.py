"""The stretched filament at CI size (issue 5, hard case "a stretched filament that
thins and breaks"): the 3D Rayleigh-Plateau thread of psph/validate/hard_cases.py at
N = 8 across its diameter (9,216 particles), started at rest with R0 (1 + 0.1 cos kz),
kR0 = 0.70.  Figures at N = 8, 10, 12: docs/validation.md, "Session 24".

Each model's test is a class of its own so that pytest-xdist (scripts/run-tests.sh,
--dist loadscope) can put them on different workers.
"""
import math

import pytest

from psph.parallel.comm import Comm
from psph.validate.cases import run_case

R0, L, SIGMA = 0.1, 0.9, 1.0
SURFACE_ENERGY = SIGMA * 2 * math.pi * R0 * L  # the straight thread's


@pytest.fixture(scope="module")
def comm():
    from mpi4py import MPI

    return Comm(MPI.COMM_SELF)


class TestDiffuseFilament:
    def test_thread_grows_at_the_linear_rate_and_pinches(self, comm):
        """DI to 9.5 t_c.  Measured (this realisation): the varicose mode of C grows at
        0.283 / t_c against the inviscid two-fluid rate 0.299 / t_c for this box (-5.4 %;
        fit up to eps = 0.15, 20 samples over 4.2 t_c); two pieces of C > 0 from 7.44 t_c
        (linear theory: the neck at the axis after ~7.4 t_c) and the neck slab empty of
        C > 0 from 8.90 t_c to the end; Sigma C drift 2e-16; kinetic energy at most 0.04
        of the thread's surface energy.  The particles' labels stay one thread (0.63 R0
        at the neck): a DI thread pinches in C (docs/validation.md)."""
        r = run_case("filament", 8, comm, {"model": "diffuse", "end": 0.30})
        m = r["metrics"]
        s = r["series"]
        assert m["completed"] and m["phase_mass_drift"] == 0.0
        assert m["colour_sum_drift"] < 1e-10 and m["momentum_rel_max"] < 1e-12
        # it starts as the perturbed thread (the relaxed C > 0 neck at 0.80 R0, eps 0.077 on
        # this lattice), not as one already cut by the diffuse interface
        assert s["neck_radius"][0] > 0.7 * R0 and 0.06 < m["mode_amplitude_initial"] < 0.1
        # the linear instability at its rate: within 15 % of the theory, fitted over >= 3 t_c
        assert m["growth_fit_span_over_tc"] > 3.0
        assert 0.85 < m["growth_rate_over_tc"] / m["growth_rate_theory_over_tc"] < 1.05, m
        # it breaks, near the time the linear growth predicts, and stays broken
        assert m["broken"] and 5.0 < m["breakup_time_over_tc"] < 9.5, m
        assert s["neck_radius"][-1] == 0.0 and s["neck_radius"][-2] == 0.0
        assert m["kinetic_energy_max"] < 0.1 * SURFACE_ENERGY


class TestCsfFilament:
    def test_thread_grows_at_the_linear_rate(self, comm):
        """CSF to 7.6 t_c (eps from 0.077 to 0.3).  Measured: 0.279 / t_c against 0.299
        (-6.9 %; fit up to eps = 0.15, 21 samples); the neck slab 0.94 -> 0.75 R0.  The CSF thread does not
        break at these numerics (it stalls at 0.4 R0 at N = 8 and 0.27 R0 at N = 12 with one
        line of particles, docs/validation.md): only its thinning is tested here."""
        r = run_case("filament", 8, comm, {"model": "csf", "end": 0.24})
        m = r["metrics"]
        assert m["completed"] and m["phase_mass_drift"] == 0.0 and m["momentum_rel_max"] < 1e-12
        assert 0.06 < m["mode_amplitude_initial"] < 0.1
        assert m["growth_fit_span_over_tc"] > 3.0
        assert 0.85 < m["growth_rate_over_tc"] / m["growth_rate_theory_over_tc"] < 1.05, m
        assert m["neck_radius_min_over_R0"] < 0.8  # the neck thins (0.94 R0 at the start)
        assert m["kinetic_energy_max"] < 0.1 * SURFACE_ENERGY
