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


def test_air_bubble_at_rest_density_ratio_1000_for_20000_steps(comm):
    """Air in water (rho 1000 / 1.2, sigma 0.072), DI potential form, 20,000 steps.
    Measured at N = 12 (12 particles per bubble diameter), the defaults since session 18
    (the bulk colour started at the bubble's Gibbs-Thomson equilibrium, shift -0.058):
    completed, kinetic energy at most 0.0032 of the surface energy (max 1.42e-6 J, end
    1.35e-6 J: no start-up transient, a slow rise to a plateau of particle noise), max |u|
    0.17 m/s in the air and 0.09 m/s in the water at the end, Laplace jump 64 Pa against
    72 Pa (11 %).  From pure +-1 bulks (equilibrium_start false, sessions 1-17) the bubble
    dissolved into the water at the start: a transient to 4.8e-5 J (0.107 of the surface
    energy) that decayed to 0.09 of it, 0.43 / 0.13 m/s at the end, jump 104 Pa (44 %).
    The end speed in the air is one realisation of a noisy gas: a ~2e-16 change in the
    kernel values (session 17, since reverted to the bit) gave 3.18 m/s, over the bound;
    a late-time statistic would make a steadier guard (docs/benchmarks.md, session 17)."""
    r = run_case("bubble_rest", 12, comm, {"model": "diffuse"})
    m = r["metrics"]
    assert r["steps"] == 20000 and m["completed"]
    assert m["kinetic_over_surface_energy_max"] < 0.02, m  # bounded, well below the surface energy
    assert m["max_speed_air"] < 2.0, m  # c_air = 89 m/s; the blow-up this guards against reached 50-100 m/s
    assert m["phase_mass_drift"] == 0.0
    assert m["colour_sum_drift"] < 1e-10
    assert m["pressure_jump"] > 0  # the bubble is compressed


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
