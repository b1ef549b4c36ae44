"""Smoothing kernels: normalisation, moments, symmetry, support, derivatives."""
import dataclasses
import itertools
import math

import numpy as np
import pytest

from psph.kernels import smoothing as S

KIDS = [info.kid for info in S.KERNELS.values()]
NAMES = list(S.KERNELS)
DIMS = [1, 2, 3]
H = 0.7  # deliberately not 1, so the h-scaling is exercised


def _name(kid):
    return next(n for n, i in S.KERNELS.items() if i.kid == kid)


params = pytest.mark.parametrize(
    "kid,dim", [(k, d) for k in KIDS for d in DIMS],
    ids=[f"{_name(k)}-{d}d" for k in KIDS for d in DIMS])


def kernel_at(kid, dim, h, xi, pts):
    """w, grad_i W(x_i - x_j) for one point xi against pts, via pair_values."""
    pts = np.atleast_2d(np.asarray(pts, float))
    x = np.ascontiguousarray(np.vstack([np.asarray(xi, float)[None, :], pts]))
    n = len(pts)
    offsets = np.array([0, n], dtype=np.int64)
    nbr = np.arange(1, n + 1, dtype=np.int32)
    wv, fv, d2v = S.pair_values(kid, dim, h, x, offsets, nbr, 1)
    grad = fv[:, None] * (x[0] - x[1:])
    return wv, grad, d2v


def radial(kid, dim, h, r, which="w"):
    f = {"w": S.w, "dw": S.dwdr, "d2": S.d2wdr2}[which]
    return np.array([f(kid, float(rr), h, dim) for rr in np.ravel(r)])


# ---------------------------------------------------------------- registry
def test_registry():
    assert set(S.KERNELS) == {"cubic_spline", "wendland_c2", "quintic_spline"}
    assert S.KERNELS["cubic_spline"].kid == S.CUBIC_SPLINE == 0
    assert S.KERNELS["wendland_c2"].kid == S.WENDLAND_C2 == 1
    assert S.KERNELS["quintic_spline"].kid == S.QUINTIC_SPLINE == 2
    for name, info in S.KERNELS.items():
        assert info.name == name
        assert info.support == 2.0
        assert info.doc
        assert S.get_kernel(name) is info
        with pytest.raises(dataclasses.FrozenInstanceError):
            info.kid = 5
    with pytest.raises(ValueError, match="cubic_spline.*wendland_c2"):
        S.get_kernel("gaussian")


def test_bad_id_and_dim():
    assert math.isnan(S.w(7, 0.1, 1.0, 2))
    assert math.isnan(S.dwdr(7, 0.1, 1.0, 2))
    assert math.isnan(S.d2wdr2(7, 0.1, 1.0, 2))
    for kid in KIDS:
        assert math.isnan(S.w(kid, 0.1, 1.0, 4))
    x = np.zeros((2, 2))
    off = np.array([0, 1], dtype=np.int64)
    nbr = np.array([1], dtype=np.int32)
    with pytest.raises(ValueError):
        S.pair_values(7, 2, 1.0, x, off, nbr, 1)
    with pytest.raises(ValueError):
        S.pair_values(0, 3, 1.0, x, off, nbr, 1)


# ---------------------------------------------------------------- constants
def test_normalisation_constants():
    h = H
    assert S.cubic_norm(h, 1) == pytest.approx(2.0 / (3.0 * h), rel=1e-15)
    assert S.cubic_norm(h, 2) == pytest.approx(10.0 / (7.0 * math.pi * h**2), rel=1e-15)
    assert S.cubic_norm(h, 3) == pytest.approx(1.0 / (math.pi * h**3), rel=1e-15)
    assert S.wendland_c2_norm(h, 1) == pytest.approx(5.0 / (8.0 * h), rel=1e-15)
    assert S.wendland_c2_norm(h, 2) == pytest.approx(7.0 / (4.0 * math.pi * h**2), rel=1e-15)
    assert S.wendland_c2_norm(h, 3) == pytest.approx(21.0 / (16.0 * math.pi * h**3), rel=1e-15)
    hm = 2.0 * h / 3.0  # Morris's smoothing length of the quintic (support 3 h_M = 2 h)
    assert S.quintic_norm(h, 1) == pytest.approx(1.0 / (120.0 * hm), rel=1e-15)
    assert S.quintic_norm(h, 2) == pytest.approx(7.0 / (478.0 * math.pi * hm**2), rel=1e-15)
    assert S.quintic_norm(h, 3) == pytest.approx(1.0 / (120.0 * math.pi * hm**3), rel=1e-15)


def _reference_w(kid, q, dim, h):
    """The kernels written straight from the formulas, in numpy."""
    q = np.asarray(q, float)
    if kid == S.CUBIC_SPLINE:
        sig = {1: 2 / (3 * h), 2: 10 / (7 * np.pi * h**2), 3: 1 / (np.pi * h**3)}[dim]
        f = np.where(q < 1, 1 - 1.5 * q**2 + 0.75 * q**3,
                     np.where(q < 2, 0.25 * (2 - q) ** 3, 0.0))
    elif kid == S.QUINTIC_SPLINE:
        hm, s = 2 * h / 3, 1.5 * q
        sig = {1: 1 / (120 * hm), 2: 7 / (478 * np.pi * hm**2), 3: 1 / (120 * np.pi * hm**3)}[dim]
        f = (np.clip(3 - s, 0, None) ** 5 - 6 * np.clip(2 - s, 0, None) ** 5
             + 15 * np.clip(1 - s, 0, None) ** 5)
    else:
        t = np.clip(1 - q / 2, 0, None)
        if dim == 1:
            f = 5 / (8 * h) * t**3 * (1.5 * q + 1)
            sig = 1.0
        else:
            sig = {2: 7 / (4 * np.pi * h**2), 3: 21 / (16 * np.pi * h**3)}[dim]
            f = t**4 * (2 * q + 1)
    return sig * f


@params
def test_matches_reference_formula(kid, dim):
    q = np.linspace(0, 2.5, 251)
    got = radial(kid, dim, H, q * H)
    np.testing.assert_allclose(got, _reference_w(kid, q, dim, H), rtol=1e-13, atol=1e-15)


# ---------------------------------------------------------------- normalisation
@params
def test_normalisation_radial_quadrature(kid, dim):
    # W is a polynomial between the joints (q = 1 for the cubic, q = 2/3, 4/3 for the
    # quintic): Gauss-Legendre is exact on each piece.
    xg, wg = np.polynomial.legendre.leggauss(16)
    total = 0.0
    joints = [0.0, 2 / 3, 1.0, 4 / 3, 2.0]
    for a, b in zip(np.multiply(joints[:-1], H), np.multiply(joints[1:], H)):
        r = 0.5 * (b - a) * xg + 0.5 * (a + b)
        jac = {1: 2.0 * np.ones_like(r), 2: 2 * np.pi * r, 3: 4 * np.pi * r**2}[dim]
        total += 0.5 * (b - a) * np.sum(wg * jac * radial(kid, dim, H, r))
    assert total == pytest.approx(1.0, abs=1e-12)


@params
def test_normalisation_cartesian_lattice(kid, dim):
    # independent of the radial measure: midpoint sum on a fine lattice
    n = {1: 400, 2: 120, 3: 40}[dim]
    dx = 4 * H / n
    g = (np.arange(n) + 0.5) * dx - 2 * H
    pts = np.array(list(itertools.product(g, repeat=dim)))
    wv, _, _ = kernel_at(kid, dim, H, np.zeros(dim), pts)
    assert wv.sum() * dx**dim == pytest.approx(1.0, abs={1: 1e-6, 2: 1e-4, 3: 2e-3}[dim])


# ---------------------------------------------------------------- moments
@params
@pytest.mark.parametrize("shift", [0.0, 0.37])
def test_gradient_moments_on_lattice(kid, dim, shift):
    dx = 1.0
    h = 2.0 * dx
    m = 5
    pts = np.array(list(itertools.product(range(-m, m + 1), repeat=dim)), float) * dx
    xi = np.full(dim, 0.5 * shift * dx)   # on a site, or off it
    V = dx**dim
    wv, grad, _ = kernel_at(kid, dim, h, xi, pts)
    # sum_j V_j W_ij ~ 1
    assert V * wv.sum() == pytest.approx(1.0, abs=5e-3)
    # sum_j V_j (x_j - x_i) (x) grad_i W_ij ~ +I  (the SPH gradient of f(x) = x)
    M = V * np.einsum("ja,jb->ab", pts - xi, grad)
    np.testing.assert_allclose(M, np.eye(dim), atol=5e-3)
    # sum_j V_j grad_i W_ij ~ 0 (exactly 0 on a lattice site, by symmetry)
    gsum = V * grad.sum(axis=0)
    np.testing.assert_allclose(gsum, 0.0, atol=1e-14 if shift == 0 else 1e-2)


# ---------------------------------------------------------------- symmetry, support
@params
def test_symmetry(kid, dim):
    rng = np.random.default_rng(1)
    r = rng.uniform(0, 2.2 * H, 50)
    assert np.array_equal(radial(kid, dim, H, r), radial(kid, dim, H, -r))
    # pair (i, j) and (j, i) give the same w, f, d2; gradients are antisymmetric
    x = np.ascontiguousarray(rng.uniform(-H, H, (2, dim)))
    off = np.array([0, 1, 2], dtype=np.int64)
    nbr = np.array([1, 0], dtype=np.int32)
    wv, fv, d2 = S.pair_values(kid, dim, H, x, off, nbr, 2)
    assert wv[0] == wv[1] and fv[0] == fv[1] and d2[0] == d2[1]
    gi = fv[0] * (x[0] - x[1])
    gj = fv[1] * (x[1] - x[0])
    assert np.array_equal(gi, -gj)
    assert np.all(gi * (x[0] - x[1]) <= 0)  # points away from increasing W


@params
def test_compact_support(kid, dim):
    for q in (2.0, 2.0 + 1e-12, 2.5, 10.0, 1e12):
        r = q * H
        assert S.w(kid, r, H, dim) == 0.0
        assert S.dwdr(kid, r, H, dim) == 0.0
        assert S.d2wdr2(kid, r, H, dim) == 0.0
    q = np.linspace(0, 2, 401)[:-1]
    assert np.all(radial(kid, dim, H, q * H) > 0)
    assert np.all(radial(kid, dim, H, q[1:] * H, "dw") < 0)  # monotone decreasing
    assert S.dwdr(kid, 0.0, H, dim) == 0.0


# ---------------------------------------------------------------- derivatives
@params
def test_derivatives_finite_differences(kid, dim):
    e = 1e-5 * H
    q = np.linspace(0.01, 1.99, 397)
    q = q[np.abs(q - 1.0) > 1e-3]
    r = q * H
    w0 = radial(kid, dim, H, r)
    wp = radial(kid, dim, H, r + e)
    wm = radial(kid, dim, H, r - e)
    dw = radial(kid, dim, H, r, "dw")
    d2 = radial(kid, dim, H, r, "d2")
    scale1 = np.abs(dw).max()
    np.testing.assert_allclose(dw, (wp - wm) / (2 * e), rtol=0, atol=1e-8 * scale1)
    dwp = radial(kid, dim, H, r + e, "dw")
    dwm = radial(kid, dim, H, r - e, "dw")
    scale2 = np.abs(d2).max()
    np.testing.assert_allclose(d2, (dwp - dwm) / (2 * e), rtol=0, atol=1e-7 * scale2)
    e2 = 1e-3 * H
    wp2 = radial(kid, dim, H, r + e2)
    wm2 = radial(kid, dim, H, r - e2)
    np.testing.assert_allclose(d2, (wp2 - 2 * w0 + wm2) / e2**2, rtol=0, atol=1e-5 * scale2)


@params
def test_continuity_at_joints(kid, dim):
    d = 1e-10
    for qj in (2 / 3, 1.0, 4 / 3, 2.0):
        for which in ("w", "dw", "d2"):
            left = radial(kid, dim, H, [(qj - d) * H], which)[0]
            right = radial(kid, dim, H, [(qj + d) * H], which)[0]
            at = radial(kid, dim, H, [qj * H], which)[0]
            scale = np.abs(radial(kid, dim, H, np.linspace(0, 2, 41) * H, which)).max()
            assert abs(left - right) < 1e-8 * scale, (qj, which)
            assert abs(left - at) < 1e-8 * scale, (qj, which)
    # everything vanishes at the edge of the support (the kernels are C2)
    for which in ("w", "dw", "d2"):
        assert abs(radial(kid, dim, H, [(2 - 1e-7) * H], which)[0]) < 1e-6 * S.w(kid, 0.0, H, dim) / H**2


# ---------------------------------------------------------------- pair_values
@params
def test_pair_values_match_scalars(kid, dim):
    from psph.kernels.neighbours import build_neighbour_list
    rng = np.random.default_rng(2)
    n = {1: 60, 2: 150, 3: 200}[dim]
    x = np.ascontiguousarray(rng.uniform(0, 4 * H, (n, dim)))
    x[5] = x[3]  # a coincident pair: f must be 0 there
    nq = n - 20
    off, nbr = build_neighbour_list(x, nq, n, 2.5 * H)  # includes pairs beyond 2h
    wv, fv, d2v = S.pair_values(kid, dim, H, x, off, nbr, nq)
    assert wv.dtype == fv.dtype == d2v.dtype == np.float64
    assert len(wv) == len(fv) == len(d2v) == len(nbr)
    ii = np.repeat(np.arange(nq), np.diff(off))
    dx = x[ii] - x[nbr]
    r2 = dx[:, 0] * dx[:, 0]  # same order as pair_values; not **2 (pow may differ by an ulp)
    for a in range(1, dim):
        r2 = r2 + dx[:, a] * dx[:, a]
    r = np.sqrt(r2)
    w_ref = radial(kid, dim, H, r)
    dw_ref = radial(kid, dim, H, r, "dw")
    d2_ref = radial(kid, dim, H, r, "d2")
    np.testing.assert_allclose(wv, w_ref, rtol=1e-13, atol=0)
    np.testing.assert_allclose(d2v, d2_ref, rtol=1e-13, atol=0)
    zero = r == 0
    assert zero.sum() == 2  # (3, 5) and (5, 3)
    assert np.all(fv[zero] == 0.0) and np.all(wv[zero] == S.w(kid, 0.0, H, dim))
    np.testing.assert_allclose(fv[~zero], dw_ref[~zero] / r[~zero], rtol=1e-13, atol=0)
    out = r >= 2 * H
    beyond = out.sum()
    assert np.all(wv[out] == 0) and np.all(fv[out] == 0) and np.all(d2v[out] == 0)
    assert beyond > 0


@pytest.mark.parametrize("name", sorted(S.KERNELS))
@pytest.mark.parametrize("dim", [1, 2, 3])
def test_pair_wf_matches_pair_values(name, dim):
    """The fused hot-path kernel pass equals the reference pass."""
    from psph.kernels.neighbours import build_neighbour_list
    from psph.kernels.smoothing import pair_wf

    rng = np.random.default_rng(7 + dim)
    x = rng.random((400, dim))
    h = 0.08
    kid = S.KERNELS[name].kid
    offsets, nbr = build_neighbour_list(x, 300, 400, 2.2 * h)
    w_ref, f_ref, _ = S.pair_values(kid, dim, h, x, offsets, nbr, 300)
    w2, f2 = pair_wf(kid, dim, h, x, offsets, nbr, 300)
    np.testing.assert_allclose(w2, w_ref, rtol=1e-12, atol=1e-14 * np.abs(w_ref).max())
    np.testing.assert_allclose(f2, f_ref, rtol=1e-12, atol=1e-14 * np.abs(f_ref).max())
