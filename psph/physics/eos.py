"""Weakly compressible equation of state (paper Eq. 9, Tait / Monaghan 1994).

    p = B ((rho / rho0_k)^gamma - 1) + p_b

with one stiffness B for every phase k (pressure continuity across an
interface at rest) and rho0_k the phase's reference density.  The paper's
B = 3.04e8 Pa (real water) forces tiny steps; psph takes B = rho0 c0^2 / gamma
with an artificial c0 from the scene's velocity scale (Mach ~ 0.1).
"""
import numpy as np
from numba import njit


@njit(cache=True, fastmath=False)
def pressure(start, end, kind, phase, rho, rho0, B, gamma, pb, p_out):
    """p for fluid particles in [start, end) (walls get their own pressure)."""
    for i in range(start, end):
        if kind[i] == 0:
            p_out[i] = B * ((rho[i] / rho0[phase[i]]) ** gamma - 1.0) + pb


@njit(cache=True, fastmath=False)
def density_from_pressure(p, rho0, B, gamma, pb):
    """Inverse EOS, clipped so that a strongly negative p gives a small density."""
    ratio = (p - pb) / B + 1.0
    if ratio < 1e-3:
        ratio = 1e-3
    return rho0 * ratio ** (1.0 / gamma)


def sound_speed(rho, rho0, B, gamma):
    """c = sqrt(dp/drho) = sqrt(gamma B / rho0 (rho/rho0)^(gamma-1)) (numpy)."""
    return np.sqrt(gamma * B / rho0 * (rho / rho0) ** (gamma - 1.0))
