r"""Normal modes of a circular (2D) or spherical (3D) interface between two viscous fluids:
the reference the oscillating-drop cases need beside Lamb's inviscid period.

Lamb's n = 2 period is the inviscid limit.  Between two viscous fluids the potential flows
inside and outside slip past each other at the interface (their tangential velocities jump
by 2 R |d'| sin n t), and the vorticity layer of thickness delta = sqrt(2 nu / omega) that
carries that jump both damps the mode and lengthens its period, by the same amount to
leading order, ~ n nu / (2 delta R) (a Stokes layer's impedance has equal real and imaginary
parts): a correction O(sqrt(nu / (omega R^2))), not O(nu).  At the case's nu = 0.01
(R = 0.2, sigma = rho = 1) it is 8.8 % of the period in 2D, 9.9 % in 3D.

Linear theory, 2D (perturbations ~ exp(s t + i n theta); 3D: the block comment above
dispersion_3d).  In each fluid
u = grad phi + curl(psi z),  laplacian phi = 0,  laplacian psi = (s / nu) psi,  p = -rho s phi:

    inside   phi = a1 (r / R)^n,   psi = b1 I_n(q1 r) / I_n(q1 R)
    outside  phi = a2 (R / r)^n,   psi = b2 K_n(q2 r) / K_n(q2 R),      q = sqrt(s / nu)

and at r = R: u_r and u_theta continuous, the shear stress
mu (d u_theta/dr - u_theta / r + (i n / r) u_r) continuous, and the normal stress jump

    (p1 - 2 mu1 d u_r1/dr) - (p2 - 2 mu2 d u_r2/dr) = sigma (n^2 - 1) eta / R^2,   s eta = u_r.

The four amplitudes have a non-zero solution where the 4 x 4 determinant vanishes; the root
near Lamb's s = i omega_0 is found by the secant method.  I_n and K_n of complex argument
(Re > 0) from their integral representations (trapezoidal rule, spectrally accurate here):

    I_n(x) = (1/pi) int_0^pi exp(x cos t) cos(n t) dt,
    K_n(x) = int_0^inf exp(-x cosh t) cosh(n t) dt.

numpy only.  Checked (tests/unit/test_viscous_modes.py) against the inviscid limit (Lamb), the
boundary-layer limit (damping = frequency shift = n nu / (2 delta R) in 2D,
(2 l + 1) nu / (4 delta R) in 3D) and Lamb's free-drop damping (n - 1)(2 n + 1) nu / R^2 of a
drop in a near-vacuum.
"""
from __future__ import annotations

import math

import numpy as np

_T_I = np.linspace(0.0, math.pi, 2049)
# numpy >= 2 names it trapezoid, 1.x trapz (pyproject allows numpy >= 1.24)
_trapezoid = getattr(np, "trapezoid", None) or np.trapz


def bessel_i(n: int, x: complex) -> complex:
    """exp(-x) I_n(x) (scaled: only ratios are used), integer n, complex x with Re x > 0."""
    f = np.exp(x * (np.cos(_T_I) - 1.0)) * np.cos(n * _T_I)
    return complex(_trapezoid(f, _T_I) / math.pi)


def bessel_k(n: int, x: complex) -> complex:
    """exp(x) K_n(x) (scaled), integer n, complex x with Re x > 0."""
    n = abs(n)
    # the integrand falls like exp(-Re x (cosh t - 1) + n t): cut where it is below ~1e-30
    t_max = 1.0
    while -x.real * (math.cosh(t_max) - 1.0) + n * t_max > -70.0:
        t_max *= 1.5
    t = np.linspace(0.0, t_max, 4097)
    f = np.exp(-x * (np.cosh(t) - 1.0)) * np.cosh(n * t)
    return complex(_trapezoid(f, t))


def _ratios(fn, n, x, sign):
    """f'/f and f''/f of f = I_n (sign +1) or K_n (sign -1), by the recurrences
    2 f' = sign (f_{n-1} + f_{n+1}),  4 f'' = f_{n-2} + 2 f_n + f_{n+2}."""
    f = fn(n, x)
    d1 = sign * 0.5 * (fn(n - 1, x) + fn(n + 1, x)) / f
    d2 = 0.25 * (fn(n - 2, x) + 2.0 * f + fn(n + 2, x)) / f
    return d1, d2


def dispersion_2d(s: complex, n: int, R: float, sigma: float, rho1: float, rho2: float,
                  mu1: float, mu2: float) -> complex:
    """The determinant whose zeros are the complex rates s of mode n (docstring)."""
    q1, q2 = np.sqrt(s * rho1 / mu1), np.sqrt(s * rho2 / mu2)
    Ip, Ipp = _ratios(bessel_i, n, q1 * R, 1.0)
    Kp, Kpp = _ratios(bessel_k, n, q2 * R, -1.0)
    r, j = R, 1j
    # per unit (a, b) at r = R: u_r, u_theta, d u_r/dr, d u_theta/dr
    ur1, ut1 = (n / r, j * n / r), (j * n / r, -q1 * Ip)
    dur1, dut1 = (n * (n - 1) / r ** 2, j * n * (q1 * Ip / r - 1 / r ** 2)), (j * n * (n - 1) / r ** 2, -q1 ** 2 * Ipp)
    ur2, ut2 = (-n / r, j * n / r), (j * n / r, -q2 * Kp)
    dur2, dut2 = (n * (n + 1) / r ** 2, j * n * (q2 * Kp / r - 1 / r ** 2)), (-j * n * (n + 1) / r ** 2, -q2 ** 2 * Kpp)

    def shear(dut, ut, ur):
        return [dut[k] - ut[k] / r + (j * n / r) * ur[k] for k in range(2)]

    t1, t2 = shear(dut1, ut1, ur1), shear(dut2, ut2, ur2)
    g = sigma * (n * n - 1) / (R ** 2 * s)  # sigma (n^2 - 1) eta / R^2 with eta = u_r1 / s
    M = np.array([
        [ur1[0], ur1[1], -ur2[0], -ur2[1]],
        [ut1[0], ut1[1], -ut2[0], -ut2[1]],
        [mu1 * t1[0], mu1 * t1[1], -mu2 * t2[0], -mu2 * t2[1]],
        [-rho1 * s - 2 * mu1 * dur1[0] - g * ur1[0], -2 * mu1 * dur1[1] - g * ur1[1],
         rho2 * s + 2 * mu2 * dur2[0], 2 * mu2 * dur2[1]],
    ], dtype=complex)
    return complex(np.linalg.det(M))


def lamb_omega_2d(n: int, R: float, sigma: float, rho1: float, rho2: float) -> float:
    return math.sqrt((n ** 3 - n) * sigma / (R ** 3 * (rho1 + rho2)))


def _continue(F, w0: float, steps: int) -> complex:
    """The root of F(s, f) near s = i w0 at f = 1, followed from f = 1e-4 (the viscosities'
    factor) in `steps` geometric stages by the secant method, each root the start of the next."""
    s = complex(0.0, w0)
    for k in range(steps + 1):
        f = 1e-4 ** (1.0 - k / steps)
        s0, s1 = s, s * (1.0 + 1e-4) + 1e-4
        f0, f1 = F(s0, f), F(s1, f)
        for _ in range(60):
            if f1 == f0:
                break
            s2 = s1 - f1 * (s1 - s0) / (f1 - f0)
            s0, f0, s1, f1 = s1, f1, s2, F(s2, f)
            if abs(s1 - s0) < 1e-12 * abs(s1):
                break
        s = s1
    return s


def normal_mode_2d(n: int, R: float, sigma: float, rho1: float, rho2: float, mu1: float, mu2: float,
                   steps: int = 8) -> complex:
    """Complex rate s = -gamma + i omega of mode n (the root that tends to Lamb's as mu -> 0),
    followed from 1e-4 of the viscosities (the root moves continuously with mu)."""
    return _continue(lambda z, f: dispersion_2d(z, n, R, sigma, rho1, rho2, f * mu1, f * mu2),
                     lamb_omega_2d(n, R, sigma, rho1, rho2), steps)


# --------------------------------------------------------------------------- 3D (a drop)
# A degree-l deformation r = R + eta Y_l of a sphere.  In each fluid the poloidal field
# u = grad(g Y) + curl curl(x f Y), laplacian (g Y) = 0, (laplacian - q^2)(f Y) = 0, p = -rho s g Y:
#     u_r = (g' + l (l + 1) f / r) Y = U Y,   u_tangential = (g / r + f / r + f') grad_sphere Y = T grad Y,
# inside g = a1 (r / R)^l, f = b1 i_l(q1 r) / i_l(q1 R); outside g = a2 (R / r)^(l+1),
# f = b2 k_l(q2 r) / k_l(q2 R) (modified spherical Bessel functions).  At r = R: U, T and the
# shear coefficient mu (T' - T / r + U / r) continuous, and
#     (p1 - 2 mu1 U1') - (p2 - 2 mu2 U2') = sigma (l - 1)(l + 2) eta / R^2,   s eta = U.

def _sph_i_ratio(l: int, x: complex) -> complex:
    """i_l'(x) / i_l(x), the modified spherical Bessel function of the first kind, 1 <= l <= 3,
    from closed forms scaled by exp(-x) (i_l' = i_{l-1} - (l + 1) i_l / x; |x| >~ 1: the
    closed forms cancel for small x, which the drop's modes, |q R| > 3, do not reach)."""
    e = np.exp(-2.0 * x)
    sh, ch = 0.5 * (1.0 - e), 0.5 * (1.0 + e)  # exp(-x) sinh x, exp(-x) cosh x
    i = [sh / x, ch / x - sh / x ** 2, (3.0 / x ** 3 + 1.0 / x) * sh - 3.0 / x ** 2 * ch]
    i.append(i[1] - 5.0 * i[2] / x)  # i_3 by the recurrence i_{l+1} = i_{l-1} - (2 l + 1) i_l / x
    return complex((i[l - 1] - (l + 1) * i[l] / x) / i[l])


def _sph_k_ratio(l: int, x: complex) -> complex:
    """k_l'(x) / k_l(x), the modified spherical Bessel function of the second kind
    (k_l ~ exp(-x) x^-1 sum of powers of 1/x, scaled by exp(x)), 1 <= l <= 3;
    k_l' = -k_{l-1} - (l + 1) k_l / x."""
    k = [1.0 / x, 1.0 / x + 1.0 / x ** 2, 1.0 / x + 3.0 / x ** 2 + 3.0 / x ** 3,
         1.0 / x + 6.0 / x ** 2 + 15.0 / x ** 3 + 15.0 / x ** 4]
    return complex((-k[l - 1] - (l + 1) * k[l] / x) / k[l])


def dispersion_3d(s: complex, l: int, R: float, sigma: float, rho1: float, rho2: float,
                  mu1: float, mu2: float) -> complex:
    """The determinant whose zeros are the complex rates s of a drop's mode l (above)."""
    q1, q2 = np.sqrt(s * rho1 / mu1), np.sqrt(s * rho2 / mu2)
    L = l * (l + 1)
    r = R
    cols = []
    for side in (1, 2):
        q, ratio = (q1, _sph_i_ratio(l, q1 * R)) if side == 1 else (q2, _sph_k_ratio(l, q2 * R))
        # potential column: g(R) = 1
        if side == 1:
            g, g1, g2 = 1.0, l / r, l * (l - 1) / r ** 2
        else:
            g, g1, g2 = 1.0, -(l + 1) / r, (l + 1) * (l + 2) / r ** 2
        U, T = g1, g / r
        dU, dT = g2, g1 / r - g / r ** 2
        pot = (U, T, dU, dT, g)
        # vortical column: f(R) = 1
        f, f1 = 1.0, q * ratio
        f2 = q * q + L / r ** 2 - 2.0 * f1 / r
        U, T = L * f / r, f / r + f1
        dU, dT = L * (f1 / r - f / r ** 2), f1 / r - f / r ** 2 + f2
        vort = (U, T, dU, dT, 0.0)
        cols.append((pot, vort))
    mu, rho = (mu1, mu2), (rho1, rho2)
    g_s = sigma * (l - 1) * (l + 2) / (R ** 2 * s)
    M = np.zeros((4, 4), dtype=complex)
    for side in (0, 1):
        sign = 1.0 if side == 0 else -1.0
        for k, (U, T, dU, dT, gR) in enumerate(cols[side]):
            c = 2 * side + k
            M[0, c] = sign * U
            M[1, c] = sign * T
            M[2, c] = sign * mu[side] * (dT - T / r + U / r)
            M[3, c] = sign * (-rho[side] * s * gR - 2.0 * mu[side] * dU)
            if side == 0:
                M[3, c] -= g_s * U
    return complex(np.linalg.det(M))


def lamb_omega_3d(l: int, R: float, sigma: float, rho1: float, rho2: float) -> float:
    return math.sqrt(l * (l - 1) * (l + 1) * (l + 2) * sigma / (R ** 3 * ((l + 1) * rho1 + l * rho2)))


def normal_mode_3d(l: int, R: float, sigma: float, rho1: float, rho2: float, mu1: float, mu2: float,
                   steps: int = 8) -> complex:
    """Complex rate of a drop's mode l (2 <= l <= 3), continued from near-inviscid as in 2D."""
    if l not in (2, 3):
        raise ValueError(f"normal_mode_3d: mode l = {l} not supported (2 or 3; the spherical Bessel "
                         "ratios are written out up to l = 3)")
    return _continue(lambda z, f: dispersion_3d(z, l, R, sigma, rho1, rho2, f * mu1, f * mu2),
                     lamb_omega_3d(l, R, sigma, rho1, rho2), steps)
