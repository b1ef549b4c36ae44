"""The box effect on a drop's n = 2 relaxation in a fully periodic box (scripts/relaxing_drop2d.yaml,
scripts/relaxing_drop_cube.yaml): the Stokes normal velocity of the deformed drop's capillary
force in the periodic box, as a fraction of the unbounded one.

For equal viscosities (lam = 1) the linear problem is one uniform fluid driven by a normal
surface force f n on the circle or sphere r = a, f = cos 2t (2D) or P2(cos t) (3D), so its
periodic solution is a Fourier sum, u_k = (I - k k / k^2) F_k / (mu k^2):

  2D:  F_T(k) = 4 pi i a J2(k a) sin 2phi / (k a) phi_hat,
       u_r(a, 0) = L^-2 sum 4 pi a J2(q) sin 2phi sin phi sin(k_x a) / (q k^2)
  3D:  F_T(k) = -4 pi i a^2 3 mu_k j2(k a) / (k a) (z_hat - mu_k k_hat),  mu_k = k_z / k,
       u_r(a z_hat) = L^-3 sum 4 pi a^2 3 mu_k (1 - mu_k^2) j2(q) sin(k_z a) / (q k^2)

(from the plane-wave expansion: F(k) = i a^(d-1) grad_q of the transform of f, whose gradient
part the projection removes).  Unbounded, the same force gives u_r = f a / (6 mu) in 2D and
2 l (l + 1) / ((2l - 1)(2l + 1)(2l + 3)) f a / mu = 12/105 f a / mu in 3D, i.e. the rates
sigma / (2 mu a) and sigma / (2.1875 mu a) at lam = 1.  The ring or shell is smoothed by a
Gaussian of width w (the sum then converges); the error is O(w^2) and is extrapolated away
from the widths given.  The printed ratio u_periodic / u_unbounded is tau / tau_box.

    scripts/in-env python scripts/periodic_stokes_mode2.py --dim 3 --side 4 --side 6 [--width 0.04 0.02]
"""
import argparse
import sys

import numpy as np

_J2_TABLE = {}


def bessel_j2(z):
    """J_2 on [0, zmax] from its integral (1/pi) int_0^pi cos(2 t - z sin t) dt, tabulated once
    (the midpoint rule converges exponentially once it has more points than z), interpolated."""
    zmax = float(np.max(z)) + 1.0
    key = int(zmax) + 1
    if key not in _J2_TABLE:
        zt = np.arange(0.0, key + 0.01, 0.004)
        nt = int(1.3 * key) + 64
        tt = (np.arange(nt) + 0.5) * np.pi / nt
        out = np.empty_like(zt)
        step = max(1, 4_000_000 // nt)
        for i in range(0, len(zt), step):
            out[i:i + step] = np.cos(2 * tt[None, :] - zt[i:i + step, None] * np.sin(tt)[None, :]).mean(axis=1)
        _J2_TABLE.clear()
        _J2_TABLE[key] = (zt, out)
    zt, jt = _J2_TABLE[key]
    return np.interp(z, zt, jt)


def sph_j2(q):
    return (3.0 / q ** 3 - 1.0 / q) * np.sin(q) - 3.0 * np.cos(q) / q ** 2


def ratio(dim: int, L: float, w: float, a: float = 1.0) -> float:
    """u_r(periodic box of side L) / u_r(unbounded) for the ring or shell smoothed by w."""
    K = 6.0 / w
    m = int(K * L / (2.0 * np.pi)) + 1
    k1 = 2.0 * np.pi / L * np.arange(-m, m + 1)
    if dim == 2:
        kx, ky = np.meshgrid(k1, k1, indexing="ij")
        k2 = kx ** 2 + ky ** 2
        k2[m, m] = 1.0
        k = np.sqrt(k2)
        q = k * a
        phi = np.arctan2(ky, kx)
        val = (4 * np.pi * a * bessel_j2(q) * np.sin(2 * phi) * np.sin(phi) * np.sin(kx * a)
               / (q * k2) * np.exp(-k2 * w * w / 2))
        val[m, m] = 0.0
        return float(val.sum()) / L ** 2 / (a / 6.0)
    kx, ky = np.meshgrid(k1, k1, indexing="ij")
    tot = 0.0
    for kz in k1:
        k2 = kx ** 2 + ky ** 2 + kz ** 2
        k2 = np.where(k2 == 0.0, 1.0, k2)  # the k = 0 term is zero (sin(0) = 0)
        k = np.sqrt(k2)
        q = k * a
        mu = kz / k
        tot += float((4 * np.pi * a * a * 3 * mu * (1 - mu ** 2) * sph_j2(q) * np.sin(kz * a)
                      / (q * k2) * np.exp(-k2 * w * w / 2)).sum())
    return tot / L ** 3 / (12.0 / 105.0 * a)


def extrapolated(dim: int, L: float, widths) -> tuple[float, list[float]]:
    """The ratio at each width and its w -> 0 limit (Richardson on the two smallest, O(w^2))."""
    widths = sorted(widths, reverse=True)
    vals = [ratio(dim, L, w) for w in widths]
    if len(vals) < 2:
        return vals[-1], vals
    w1, w2 = widths[-2], widths[-1]
    v1, v2 = vals[-2], vals[-1]
    return v2 + (v2 - v1) * w2 ** 2 / (w1 ** 2 - w2 ** 2), vals


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--dim", type=int, choices=(2, 3), default=3)
    ap.add_argument("--side", type=float, action="append", help="box side in drop radii (repeatable)")
    ap.add_argument("--width", type=float, nargs="+", default=None,
                    help="Gaussian widths of the force, in radii (default 0.04 0.02)")
    args = ap.parse_args(argv)
    sides = args.side or ([8.0, 12.0] if args.dim == 2 else [4.0, 6.0])
    widths = args.width or [0.04, 0.02]
    if any(s <= 2.0 for s in sides):
        ap.error("--side must exceed the drop's diameter (2 radii)")
    if any(w <= 0.0 or w > 0.2 for w in widths):
        ap.error("--width must be in (0, 0.2] radii")
    for L in sides:
        r, vals = extrapolated(args.dim, L, widths)
        print(f"{args.dim}D periodic box of side {L:g} a: u / u_unbounded "
              + " ".join(f"{v:.4f} (w {w:g})" for v, w in zip(vals, sorted(widths, reverse=True)))
              + f" -> {r:.4f}; tau_box = {1.0 / r:.4f} tau")
    return 0


if __name__ == "__main__":
    sys.exit(main())
