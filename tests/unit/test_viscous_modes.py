"""psph/validate/viscous_modes.py: the viscous normal mode of a circular interface, the
oscillating drop's reference beside Lamb's inviscid period.  Checked against what is known
independently of the code: the Bessel functions' Wronskian, Lamb's inviscid limit, and the
boundary-layer limit (a Stokes layer carrying the potential flows' slip damps the mode and
lowers its frequency by the same n nu / (2 delta R), delta = sqrt(2 nu / omega))."""
import cmath
import math

import pytest

from psph.validate.viscous_modes import (_sph_i_ratio, _sph_k_ratio, bessel_i, bessel_k, lamb_omega_2d,
                                        lamb_omega_3d, normal_mode_2d, normal_mode_3d)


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


def test_the_drop_inviscid_limit_is_lambs_frequency():
    for l in (2, 3):
        w0 = lamb_omega_3d(l, 0.2, 1.0, 1.0, 0.5)
        s = normal_mode_3d(l, 0.2, 1.0, 1.0, 0.5, 1e-9, 1e-9)
        assert s.imag == pytest.approx(w0, rel=2e-4)


@pytest.mark.parametrize("l", [2, 3])
def test_drop_small_viscosity_gives_the_boundary_layer_damping_and_frequency_shift(l):
    # the slip of the potential flows, T1 - T2 = (2 l + 1) / (l (l + 1)) per unit normal speed,
    # carried by two Stokes layers; the kinetic energy R^3 (2 l + 1) / (2 l (l + 1)) per unit
    # int Y^2: gamma = (2 l + 1) nu / (4 delta R)
    R, nu = 0.2, 1e-6
    w0 = lamb_omega_3d(l, R, 1.0, 1.0, 1.0)
    delta = math.sqrt(2.0 * nu / w0)
    gamma_bl = (2 * l + 1) * nu / (4.0 * delta * R)
    s = normal_mode_3d(l, R, 1.0, 1.0, 1.0, nu, nu)
    assert -s.real == pytest.approx(gamma_bl, rel=0.03)
    assert w0 - s.imag == pytest.approx(gamma_bl, rel=0.05)


@pytest.mark.parametrize("l", [1, 2, 3])
def test_spherical_bessel_ratios_satisfy_their_differential_equation(l):
    # y = i_l or k_l solves x^2 y'' + 2 x y' - (x^2 + l (l + 1)) y = 0; with r = y'/y:
    # x^2 (r' + r^2) + 2 x r - (x^2 + l (l + 1)) = 0, r' by a central difference
    for ratio in (_sph_i_ratio, _sph_k_ratio):
        for x in (3.0 + 4.0j, 9.0 + 8.0j):
            e = 1e-5
            r = ratio(l, x)
            dr = (ratio(l, x + e) - ratio(l, x - e)) / (2 * e)
            assert abs(x * x * (dr + r * r) + 2 * x * r - (x * x + l * (l + 1))) < 1e-6 * abs(x * x)


def test_a_drop_in_a_near_vacuum_damps_at_lambs_free_drop_rate():
    # ../shared/VALIDATION.md: gamma = (n - 1)(2 n + 1) nu / R^2 for a 3D drop in vacuum
    # (ambient 1000 x lighter and as viscous kinematically: its slip layer carries no energy)
    R, nu, n = 0.2, 0.001, 2
    s = normal_mode_3d(n, R, 1.0, 1.0, 1e-3, nu, nu * 1e-3)
    assert -s.real == pytest.approx((n - 1) * (2 * n + 1) * nu / R ** 2, rel=0.02)
    assert s.imag == pytest.approx(lamb_omega_3d(n, R, 1.0, 1.0, 1e-3), rel=1e-3)
