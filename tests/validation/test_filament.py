"""The stretched filament at CI size (issue 5, hard case "a stretched filament that
thins and breaks"): the 3D Rayleigh-Plateau thread of psph/validate/hard_cases.py at
N = 8 across its diameter (9,216 particles), started at rest with R0 (1 + 0.1 cos kz),
kR0 = 0.70, off the lattice's symmetry planes by the case's default offset (0.3 dx; since
session 25).  Figures: docs/validation.md, "Session 25" and "Session 24" (the start on the
symmetry planes).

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
        0.291 / t_c against the inviscid two-fluid rate 0.299 / t_c for this box (-2.9 %;
        fit up to eps = 0.15, 14 samples over 2.9 t_c, from eps 0.103); cut from 6.93 t_c
        (the largest piece of C > 0 no longer spans the period: its z-gap 0.9 -> 3.6 -> 9 dx
        over three samples) and the neck slab empty of C > 0 from 7.34 t_c to the end (linear
        theory: the neck at the axis after ~7.7 t_c from eps 0.1); Sigma C drift 2e-16;
        kinetic energy at most 0.04 of the thread's surface energy.  (On the symmetry planes,
        session 24: -5.4 %, the neck slab empty from 7.44 t_c.)
        A DI thread pinches in C: the particles' labels may stay in the neck
        (docs/validation.md)."""
        r = run_case("filament", 8, comm, {"model": "diffuse", "end": 0.30})
        m = r["metrics"]
        s = r["series"]
        assert m["completed"] and m["phase_mass_drift"] == 0.0
        assert m["colour_sum_drift"] < 1e-10 and m["momentum_rel_max"] < 1e-12
        # it starts as the perturbed thread (the relaxed C > 0 neck at 0.77 R0, eps 0.103 on
        # this lattice), not as one already cut by the diffuse interface
        assert s["neck_radius"][0] > 0.7 * R0 and 0.09 < m["mode_amplitude_initial"] < 0.115
        # the linear instability at its rate: within 15 % of the theory, fitted over a window
        # of >= 12 samples (eps 0.103 -> 0.15 spans 2.9 t_c; from the 0.077 of the start on
        # the symmetry planes it was 4.2)
        assert m["growth_fit_samples"] >= 12 and m["growth_fit_span_over_tc"] > 2.5
        assert 0.85 < m["growth_rate_over_tc"] / m["growth_rate_theory_over_tc"] < 1.05, m
        # it breaks, near the time the linear growth predicts, and stays broken
        assert m["broken"] and 5.0 < m["breakup_time_over_tc"] < 9.5, m
        assert s["neck_radius"][-1] == 0.0 and s["neck_radius"][-2] == 0.0
        assert m["kinetic_energy_max"] < 0.1 * SURFACE_ENERGY


class TestCsfFilament:
    def test_thread_grows_at_the_linear_rate_and_breaks(self, comm):
        """CSF to 11.4 t_c.  Measured (this realisation): the mode grows at 0.282 / t_c against
        0.299 (-5.7 %; fit up to eps = 0.15, 16 samples over 3.3 t_c, from eps 0.102); the
        neck slab 0.89 R0 at the start, 0.26 R0 at 10.1 t_c; cut from 10.10 t_c (the largest
        piece's z-gap 1.47 -> 1.55 -> 12.5 dx): the thread pinches off on both sides of a
        satellite drop that stays in the neck slab (the slab empties only at 16.8 t_c).
        Started on the lattice's symmetry planes (offset 0, sessions 4-24) the thread stalled
        at 0.40 R0, its last ring of particles held by the symmetry (docs/validation.md
        "Session 25")."""
        r = run_case("filament", 8, comm, {"model": "csf", "end": 0.36})
        m = r["metrics"]
        assert m["completed"] and m["phase_mass_drift"] == 0.0 and m["momentum_rel_max"] < 1e-12
        assert 0.09 < m["mode_amplitude_initial"] < 0.115
        assert m["growth_fit_samples"] >= 12 and m["growth_fit_span_over_tc"] > 2.5
        assert 0.85 < m["growth_rate_over_tc"] / m["growth_rate_theory_over_tc"] < 1.05, m
        assert m["neck_radius_min_over_R0"] < 0.33, m  # past the 0.40 R0 of the symmetric start
        # it breaks, after the linear estimate (~7.7 t_c from eps 0.1), and stays cut
        assert m["broken"] and 7.0 < m["breakup_time_over_tc"] < 11.4, m
        gap = r["series"]["largest_piece_gap"]
        assert min(gap[-3:]) > 5 * 1.5 * (2 * R0 / 8)
        # Energy: the kinetic energy (0.15 of the surface energy by 11.4 t_c: the thread's
        # surface becomes drops) cannot exceed the surface energy a thread can release, down to
        # one sphere of its volume per wavelength
        r_sphere = (0.75 * R0 ** 2 * L) ** (1.0 / 3.0)
        released = SURFACE_ENERGY - SIGMA * 4 * math.pi * r_sphere ** 2
        assert m["kinetic_energy_max"] < released, (m["kinetic_energy_max"], released)
