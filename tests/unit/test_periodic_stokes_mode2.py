"""scripts/periodic_stokes_mode2.py: the periodic Fourier sum of a drop's n = 2 capillary flow
tends to the unbounded Stokes solution (2D sigma / (2 mu a), 3D 12/105 f a / mu) as the box
grows, with the images' leading decay (1/L^2 in 2D, 1/L^3 in 3D)."""
import importlib.util
import math
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location("periodic_stokes_mode2", ROOT / "scripts" / "periodic_stokes_mode2.py")
mod = importlib.util.module_from_spec(spec)
spec.loader.exec_module(mod)


def test_bessel_j2_against_its_series():
    z = np.array([0.0, 0.5, 1.0, 3.0, 7.5])
    series = sum((-1) ** k / (math.factorial(k) * math.factorial(k + 2)) * (z / 2) ** (2 * k + 2)
                 for k in range(30))
    assert np.allclose(mod.bessel_j2(z), series, atol=2e-6)


def _limit(dim, sides, widths, power):
    # 1 - u = c / L^power once the smoothing is extrapolated away: c and the limit of u
    u = [mod.extrapolated(dim, L, widths)[0] for L in sides]
    c = (u[1] - u[0]) / (sides[0] ** -power - sides[1] ** -power)
    return u, u[1] + c * sides[1] ** -power, (1 - u[0]) / (1 - u[1])


def test_2d_periodic_sum_tends_to_the_unbounded_rate():
    u, u_inf, r = _limit(2, (8.0, 16.0), (0.04, 0.02), 2)
    assert 0.85 < u[0] < 0.95 and u[0] < u[1] < 1.0
    assert abs(r - 4.0) < 0.2            # the images' 1/L^2
    assert abs(u_inf - 1.0) < 0.005      # -> u_r = f a / (6 mu): rate sigma / (2 mu a)


def test_3d_periodic_sum_tends_to_the_unbounded_rate():
    u, u_inf, r = _limit(3, (4.0, 6.0), (0.08, 0.04), 3)
    assert u[0] < u[1] < 1.0
    assert abs(r - 3.375) < 0.3          # the images' 1/L^3
    assert abs(u_inf - 1.0) < 0.01       # -> 12/105 f a / mu: tau = 2.1875 mu a / sigma
