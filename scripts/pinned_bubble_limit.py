"""The largest static bubble a circular orifice can hold: Young-Laplace, axisymmetric.

    python scripts/pinned_bubble_limit.py [R_O] [--sigma S] [--drho D] [--g G] [--volume V ...]

A gas bubble pinned at the rim of an orifice of radius R_O [m] in a horizontal plate,
under a liquid heavier by D [kg/m^3], is an inverted pendant drop: its profile from the
apex obeys (arclength s, tangent angle phi, depth z below the apex, lengths in units of
the capillary length l_c = sqrt(S / (D G)))

    dx/ds = cos phi,   dz/ds = sin phi,   dphi/ds = 2/b - z - sin(phi)/x,

b the apex radius.  Each b gives, where the profile comes back in to x = R_O below its
equator, one pinned bubble; the volume above the plate along that family rises to a
maximum V_max and falls again.  A bubble held at the rim with more gas than V_max has
no static shape and must leave the plate: the quasi-static detachment volume, with
which a slowly fed bubble (Q -> 0) detaches.  Tate's balance 2 pi R_O S / (D G) is its
small-orifice limit (R_O / l_c -> 0).  Prints V_max, Tate's volume, their ratio and the
apex radius and height of the last static bubble; with --volume V [m^3] also the static
shape of that gas volume (its height, to compare with a run's bubble).  No scipy: classical RK4 in numpy.
"""
import argparse
import math

import numpy as np


def _rhs(y, b):
    x, z, phi = y[0], y[1], y[2]
    sin, cos = np.sin(phi), np.cos(phi)
    return np.array([cos, sin, 2.0 / b - z - sin / x, np.pi * x * x * sin])


def pinned_family(b, r, ds=2e-3, s_max=12.0):
    """The pinned bubbles with apex radii ``b`` (array, units of l_c) at contact radius
    ``r``: for each b the volume and height (units l_c^3, l_c) where the profile first
    comes back in to x = r below its equator (the "neck" crossing, NaN if the neck stays
    wider than r) and where it next goes out through x = r past a neck narrower than r
    (the "necked" crossing, NaN if none before the profile closes).  Following the
    family from small caps, the contact slides down the profile: through the equator,
    onto the neck, past it; the two crossings are its two branches there."""
    b = np.asarray(b, dtype=float)
    s0 = np.minimum(1e-3 * b, ds)
    # series start at the apex: a sphere of radius b to second order
    y = np.array([s0, s0 * s0 / (2 * b), s0 / b, np.pi * s0 ** 4 / (4 * b)])
    out = np.full((2, 2, len(b)), np.nan)        # [branch][volume, height][b]
    alive = np.ones(len(b), bool)
    n_ext = np.zeros(len(b), int)    # extrema of x passed: 1 past the equator, 2 past the neck
    s = 0.0
    while s < s_max and alive.any():
        k1 = _rhs(y, b)
        k2 = _rhs(y + 0.5 * ds * k1, b)
        k3 = _rhs(y + 0.5 * ds * k2, b)
        k4 = _rhs(y + ds * k3, b)
        y1 = y + ds / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        s += ds
        n_ext += alive & (np.sign(np.cos(y1[2])) != np.sign(np.cos(y[2])))
        f = (y[0] - r) / np.where(y[0] != y1[0], y[0] - y1[0], 1.0)
        hit_in = alive & (n_ext == 1) & (y[0] >= r) & (y1[0] < r)
        hit_out = alive & (n_ext == 2) & (y[0] < r) & (y1[0] >= r)
        for branch, hit in ((0, hit_in), (1, hit_out)):
            out[branch, 0, hit] = (y[3] + f * (y1[3] - y[3]))[hit]
            out[branch, 1, hit] = (y[1] + f * (y1[1] - y[1]))[hit]
        # done once past the necked crossing, at the next bulge, or where the profile closes
        alive &= ~hit_out & (n_ext < 3) & (y1[0] > 0.0)
        y = np.where(alive, y1, y)
    return out


def _b_star(r, nb=200, tol=1e-9):
    """The largest apex radius (units l_c) with a neck crossing of x = r: where the
    neck's narrowest point is r; and the step of the bracketing scan."""
    bs = np.linspace(0.3 * r, 6.0, nb)
    has = ~np.isnan(pinned_family(bs, r)[0, 0])
    if not has.any():
        raise ValueError(f"no pinned bubble found for R_O / l_c = {r:.4g}")
    i = np.flatnonzero(has)[-1]
    lo, hi = bs[i], bs[min(i + 1, nb - 1)]
    while hi - lo > tol:
        grid = np.linspace(lo, hi, 17)
        has = ~np.isnan(pinned_family(grid, r)[0, 0])
        j = np.flatnonzero(has)[-1]
        lo, hi = grid[j], grid[min(j + 1, 16)]
    return lo, bs[1] - bs[0]


def max_pinned_volume(r_o, sigma, drho, g, tol=1e-9):
    """V_max [m^3] of a bubble pinned at radius r_o [m], with the apex radius b [m] and
    the height [m] of that bubble.

    Along the family the volume rises on the neck branch as b grows, up to the b*
    where the neck's narrowest point is the orifice's radius; past b* there is no
    pinned shape.  On the necked branch (b falling again from b*) the volume rises a
    little further, then falls: V_max lies there, a little below b* (Wente 1980: a
    narrow opening holds necked drops before instability).  b* is bracketed by a scan
    and narrowed by 16-fold grids to tol; then the maximum by 32-fold grids."""
    lc = math.sqrt(sigma / (drho * g))
    r = r_o / lc
    b_star, step = _b_star(r, tol=tol)
    left, right = max(0.3 * r, b_star - 8 * step), b_star
    while True:
        grid = np.linspace(left, right, 33)
        fam = pinned_family(grid, r)
        vol = np.where(np.isnan(fam[:, 0]), -np.inf, fam[:, 0])
        branch, k = np.unravel_index(np.argmax(vol), vol.shape)
        if right - left <= tol:
            break
        left, right = grid[max(k - 1, 0)], grid[min(k + 1, 32)]
    v, height, b = fam[branch, 0, k], fam[branch, 1, k], grid[k]
    return v * lc ** 3, b * lc, height * lc


def static_shape(r_o, volume, sigma, drho, g, n=400):
    """The static bubble of ``volume`` [m^3] pinned at r_o [m], the first met as the
    volume grows along the family (neck branch, then the necked branch): its apex
    radius [m] and height [m], or None if the volume exceeds V_max."""
    lc = math.sqrt(sigma / (drho * g))
    r = r_o / lc
    v = volume / lc ** 3
    b_star, _ = _b_star(r)
    neck = np.linspace(0.3 * r, b_star, n)
    necked = np.linspace(b_star, 0.3 * r, n)
    fa, fb = pinned_family(neck, r)[0], pinned_family(necked, r)[1]
    bs = np.concatenate([neck, necked])
    vol = np.concatenate([fa[0], fb[0]])
    hgt = np.concatenate([fa[1], fb[1]])
    ok = ~np.isnan(vol)
    bs, vol, hgt = bs[ok], vol[ok], hgt[ok]
    k = np.flatnonzero((vol[:-1] <= v) & (vol[1:] > v))
    if not len(k):
        return None
    k = k[0]
    f = (v - vol[k]) / (vol[k + 1] - vol[k])
    return (bs[k] + f * (bs[k + 1] - bs[k])) * lc, (hgt[k] + f * (hgt[k + 1] - hgt[k])) * lc


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("r_o", nargs="?", type=float, default=1.0e-3, help="orifice radius [m]")
    ap.add_argument("--sigma", type=float, default=0.072)
    ap.add_argument("--drho", type=float, default=999.0)
    ap.add_argument("--g", type=float, default=9.81)
    ap.add_argument("--volume", type=float, action="append", default=[],
                    help="also the static shape of this gas volume [m^3] above the plate (repeatable)")
    a = ap.parse_args(argv)
    if a.r_o <= 0 or a.sigma <= 0 or a.drho <= 0 or a.g <= 0 or any(v <= 0 for v in a.volume):
        ap.error("the orifice radius, sigma, drho, g and the volumes must be positive")
    try:
        v, b, height = max_pinned_volume(a.r_o, a.sigma, a.drho, a.g)
    except ValueError as e:        # an orifice far wider than the capillary length
        ap.error(str(e))
    tate = 2 * math.pi * a.r_o * a.sigma / (a.drho * a.g)
    lc = math.sqrt(a.sigma / (a.drho * a.g))
    print(f"orifice radius {a.r_o * 1e3:.4g} mm, capillary length {lc * 1e3:.4g} mm "
          f"(R_O / l_c = {a.r_o / lc:.4f})")
    print(f"V_max  = {v * 1e9:.2f} mm^3 (d_eq {(6 * v / math.pi) ** (1 / 3) * 1e3:.3f} mm), "
          f"apex radius {b * 1e3:.3f} mm, height {height * 1e3:.3f} mm")
    print(f"Tate   = {tate * 1e9:.2f} mm^3;  V_max / Tate = {v / tate:.4f}")
    for vol in a.volume:
        shape = static_shape(a.r_o, vol, a.sigma, a.drho, a.g)
        if shape is None:
            print(f"V = {vol * 1e9:.2f} mm^3: no static shape (above V_max): the bubble must leave")
        else:
            print(f"V = {vol * 1e9:.2f} mm^3: static, apex radius {shape[0] * 1e3:.3f} mm, "
                  f"height {shape[1] * 1e3:.3f} mm")


if __name__ == "__main__":
    main()
