"""Hard two-phase cases at CI size (issue 5): each must run to the end without
blow-up, with bounded kinetic energy and exact phase masses (and the sum of C
for DI).  Figures at full size: docs/validation.md (scripts/validation-sweep-two-phase.sh).
"""
import math

import numpy as np
import pytest

from psph.parallel.comm import Comm
from psph.validate.cases import run_case


@pytest.fixture(scope="module")
def comm():
    from mpi4py import MPI

    return Comm(MPI.COMM_SELF)


@pytest.mark.parametrize("model", ["diffuse", "csf"])
def test_air_bubble_at_rest_density_ratio_1000_for_20000_steps(comm, model):
    """Air in water at exactly 1000:1 (rho 1000 / 1.0, sigma 0.072), 20,000 steps, N = 12,
    the stress form of either model (the case's defaults since session 22) and the bubble
    scenes' kernel, Wendland C2 at h = 1.3 dx (the case's default since session 25).
    Measured with these defaults (docs/validation.md "Session 25", six realisations per
    model, option offset): kinetic energy at most 0.0013-0.0020 of the surface energy (DI)
    and 0.0042-0.0075 (CSF); max |u| in the air at the end 0.02-0.13 m/s (DI) and
    0.04-0.18 m/s (CSF); the second half's mean pressure jump 70.2-76.4 Pa (DI) and
    69.1-71.2 Pa (CSF) against 72 Pa (0.2-6.1 % and 1.2-4.1 %).  This realisation (offset 0):
    DI 0.0016, 0.02 m/s, 70.2 Pa (3.0 %); CSF 0.0059, 0.04 m/s, 69.5 Pa (3.9 %).  The bounds
    are about twice the ensemble's worst (they were 0.03, 2 m/s and 15 % with the cubic spline
    at 1.5 dx, whose gas kept 5-10 times the kinetic energy: 0.013-0.024 of the surface energy,
    0.08-1.15 m/s, session 22).  The diffuse potential form (sessions 9-21) burst in two of
    six realisations with the cubic (to 0.038 of the surface energy; from ~18,000 steps,
    4.5 m/s in the air at 20,000): the speed bound guards against such a burst, besides a
    blow-up (50-100 m/s; c_air = 85 m/s)."""
    r = run_case("bubble_rest", 12, comm, {"model": model})
    m = r["metrics"]
    assert r["steps"] == 20000 and m["completed"]
    assert m["kinetic_over_surface_energy_max"] < 0.015, m  # bounded, well below the surface energy
    assert m["max_speed_air"] < 0.5, m
    assert m["phase_mass_drift"] == 0.0
    # the bubble holds its Laplace pressure: the second half's mean jump (the end value is
    # one sample of the noisy gas: 49-77 Pa over the ensemble)
    assert m["laplace_error_late_mean"] < 0.08, m
    if model == "diffuse":
        assert m["colour_sum_drift"] < 1e-10
        assert m["momentum_rel_max"] < 1e-12  # the stress form conserves momentum


@pytest.mark.parametrize("model", ["diffuse", "csf"])
def test_drop_with_viscosity_ratio_100(comm, model):
    """Square drop, mu_drop / mu_ambient = 100: relaxes towards the circle without blow-up."""
    r = run_case("viscous_drop", 12, comm, {"model": model, "end": 0.3})
    m = r["metrics"]
    assert m["completed"] and m["t_end"] == pytest.approx(0.3)
    assert m["phase_mass_drift"] == 0.0
    assert m["kinetic_energy_final"] <= m["kinetic_energy_max"]
    # The square's corners round off.  rms deviation of the interface (csf: the phases;
    # diffuse: C = 0) from the circle, initially 11 %: measured at t = 0.3, N = 12,
    # csf 1.1 %, diffuse 9.6 % — at 12 particles across the side the diffuse interface
    # (eps = h = 1.3 dx, 4.16 eps = 0.45 of the side) is barely resolved and the drop
    # relaxes more slowly (peak kinetic energy 9e-4 against 1.2e-2; docs/validation.md).
    assert m["radius_error"] < (0.03 if model == "csf" else 0.105), m
    if model == "diffuse":
        assert m["colour_sum_drift"] < 1e-10
