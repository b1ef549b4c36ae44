"""psph/validate/viscous_modes.py: the viscous normal mode of a circular interface, the
oscillating drop's reference beside Lamb's inviscid period.  Checked against what is known
independently of the code: the Bessel functions' Wronskian, Lamb's inviscid limit, and the
boundary-layer limit (a Stokes layer carrying the potential flows' slip damps the mode and
lowers its frequency by the same n nu / (2 delta R), delta = sqrt(2 nu / omega))."""
import cmath
import math

import pytest

from psph.validate.viscous_modes import bessel_i, bessel_k, lamb_omega_2d, normal_mode_2d


@pytest.mark.parametrize("x", [0.5 + 0.2j, 3.0 + 4.0j, 12.0 + 12.0j, 60.0 + 55.0j])
@pytest.mark.parametrize("n", [1, 2, 3])
def test_scaled_bessel_functions_satisfy_the_wronskian(n, x):
    # I_n K_{n+1} + I_{n+1} K_n = 1 / x (the exp(-x), exp(x) scalings cancel in the products)
    w = bessel_i(n, x) * bessel_k(n + 1, x) + bessel_i(n + 1, x) * bessel_k(n, x)
    assert abs(w * x - 1.0) < 1e-9


def test_bessel_functions_at_a_real_argument_match_the_tables():
    # K_0(1) = 0.4210244382 (Abramowitz & Stegun, Table 9.8: e^x K_0(x) = 1.1444630797 at x = 1)
    assert bessel_k(0, 1.0 + 0j) == pytest.approx(1.1444630797, rel=1e-9)
    assert bessel_i(0, 1.0 + 0j) * cmath.exp(1.0) == pytest.approx(1.2660658778, rel=1e-9)  # I_0(1)


def test_the_inviscid_limit_is_lambs_frequency():
    w0 = lamb_omega_2d(2, 0.2, 1.0, 1.0, 1.0)
    s = normal_mode_2d(2, 0.2, 1.0, 1.0, 1.0, 1e-9, 1e-9)
    assert s.imag == pytest.approx(w0, rel=2e-4)
    assert 0.0 < -s.real < 2e-3 * w0


@pytest.mark.parametrize("n", [2, 3])
def test_small_viscosity_gives_the_boundary_layer_damping_and_an_equal_frequency_shift(n):
    R, nu = 0.2, 1e-6
    w0 = lamb_omega_2d(n, R, 1.0, 1.0, 1.0)
    delta = math.sqrt(2.0 * nu / w0)
    gamma_bl = n * nu / (2.0 * delta * R)
    s = normal_mode_2d(n, R, 1.0, 1.0, 1.0, nu, nu)
    assert -s.real == pytest.approx(gamma_bl, rel=0.03)
    assert w0 - s.imag == pytest.approx(gamma_bl, rel=0.05)


def test_the_case_viscosity_lengthens_the_period_by_several_per_cent():
    # nu = 0.01 (the oscillating_drop case): the correction is O(sqrt(nu / (omega R^2))) ~ 0.1
    w0 = lamb_omega_2d(2, 0.2, 1.0, 1.0, 1.0)
    s = normal_mode_2d(2, 0.2, 1.0, 1.0, 1.0, 0.01, 0.01)
    assert 1.05 < w0 / s.imag < 1.12
