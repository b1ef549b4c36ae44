"""Shear moduli of the particle lattice under a background pressure, per kernel and h / dx.

Under a uniform pressure p_b the SPH pressure term  -p_b sum_j (V_i^2 + V_j^2) grad_i W_ij
is the force of a pair potential 2 p_b V^2 W(r) between particles of volume V, so the
particles form an elastic solid whose energy per unit volume is p_b sum_j V W_ij (the
number density sum of a particle, times p_b).  The integral of W is the same under any
volume-preserving strain, so a continuum has no shear modulus; the lattice sum departs
from the integral, and that departure's second derivative under a shear is the modulus
the background pressure gives the particles.  It acts like an elastic skin on a moving
interface (a too-fast oscillating drop, a square drop remembering its corners, a shear
drop that un-deforms at a high p_b; docs/validation.md, "Kernel").

For the square (2D) and cubic (3D) lattice of spacing 1 the script prints
mu / p_b = (1/4) d2/ds2 sum_j W(|F x_j|) for the pure shears F = diag(e^s, e^-s[, 1]) along
the lattice axes (the modulus (C11 - C12) / 2) and at 45 degrees to them (C44), for
every kernel of psph.kernels.smoothing.

    scripts/in-env python scripts/lattice_shear_moduli.py [--dim 2] [--h 1.3 1.5 1.725 ...]
"""
import argparse

import numpy as np

from psph.kernels import smoothing


def lattice_energy(kid: int, dim: int, h: float, F: np.ndarray) -> float:
    """sum_j W(|F x_j|) over the lattice points x_j != 0 (spacing 1), with V = 1."""
    n = int(np.ceil(2.0 * h * np.abs(np.linalg.inv(F)).sum(axis=1).max())) + 2
    g = np.arange(-n, n + 1, dtype=float)
    X = np.stack(np.meshgrid(*([g] * dim), indexing="ij"), axis=-1).reshape(-1, dim)
    X = X[(X ** 2).sum(axis=1) > 0]
    r = np.sqrt(((X @ F.T) ** 2).sum(axis=1))
    r = r[r < 2.0 * h]
    return float(sum(smoothing.w(kid, float(ri), h, dim) for ri in r))


def shear_moduli(kid: int, dim: int, h: float, ds: float = 1e-3) -> tuple[float, float]:
    """(mu_axes, mu_45) / p_b of the lattice: pure shear along the axes and at 45 degrees."""
    out = []
    for angle in (0.0, np.pi / 4):
        c, s = np.cos(angle), np.sin(angle)
        Q = np.eye(dim)
        Q[:2, :2] = [[c, -s], [s, c]]

        def e(t):
            D = np.eye(dim)
            D[0, 0], D[1, 1] = np.exp(t), np.exp(-t)
            return lattice_energy(kid, dim, h, Q @ D @ Q.T)

        out.append(0.25 * (e(ds) - 2.0 * e(0.0) + e(-ds)) / ds ** 2)
    return out[0], out[1]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--dim", type=int, default=2, choices=(2, 3))
    ap.add_argument("--h", type=float, nargs="+", default=[1.3, 1.5, 1.65, 1.725, 2.0],
                    help="h / dx values (support 2h for every kernel)")
    a = ap.parse_args()
    if any(not (0.5 <= h <= 4.0) for h in a.h):
        ap.error(f"--h takes h / dx between 0.5 and 4 (got {a.h})")
    print(f"{a.dim}D lattice, mu / p_b (pure shear along the axes | at 45 degrees)")
    print(f"{'h/dx':>6s} " + " ".join(f"{name:>26s}" for name in smoothing.KERNELS))
    for h in a.h:
        cells = []
        for info in smoothing.KERNELS.values():
            m0, m45 = shear_moduli(info.kid, a.dim, h)
            cells.append(f"{m0:+.2e} | {m45:+.2e}".rjust(26))
        print(f"{h:6.3f} " + " ".join(cells))


if __name__ == "__main__":
    main()
