r"""SPH smoothing kernels: cubic spline (M4), Wendland C2 and quintic spline (M6), 1D/2D/3D.

All kernels have compact support :math:`r < 2h`; with :math:`q = r/h`,

Cubic spline (Monaghan & Lattanzio 1985; Monaghan 1992, 2005)::

    W(q) = sigma_d * { 1 - 3/2 q^2 + 3/4 q^3      0 <= q < 1
                     { 1/4 (2 - q)^3              1 <= q < 2
                     { 0                          q >= 2

    sigma_1 = 2 / (3 h),  sigma_2 = 10 / (7 pi h^2),  sigma_3 = 1 / (pi h^3)

    dW/dr   = sigma_d / h   * { -3 q + 9/4 q^2   ;  -3/4 (2 - q)^2 }
    d2W/dr2 = sigma_d / h^2 * { -3 + 9/2 q       ;   3/2 (2 - q)   }

W, dW/dr and d2W/dr2 are continuous (the third derivative jumps at q = 1, 2).

Wendland C2 (Wendland 1995; Dehnen & Aly 2012), written with support 2h,
t = 1 - q/2, for 0 <= q < 2 (zero beyond):

    1D:     W = sigma_1 t^3 (3/2 q + 1),        sigma_1 = 5 / (8 h)
            dW/dr   = -3 sigma_1 q t^2 / h
            d2W/dr2 = -3 sigma_1 t (1 - 3/2 q) / h^2
    2D/3D:  W = sigma_d t^4 (2 q + 1),          sigma_2 = 7 / (4 pi h^2),
                                                sigma_3 = 21 / (16 pi h^3)
            dW/dr   = -5 sigma_d q t^3 / h
            d2W/dr2 = -5 sigma_d t^2 (1 - 2 q) / h^2

Quintic spline (M6; Morris, Fox & Zhu 1997, Morris 2000), written with support
2h like the others: Morris's smoothing length is h_M = 2h/3 and s = r/h_M = 3q/2,
for 0 <= s < 3 (zero beyond)::

    W = sigma_d * [ (3 - s)^5 - 6 (2 - s)^5 + 15 (1 - s)^5 ]   (each term only
                                                                 where positive)
    sigma_1 = 1 / (120 h_M),  sigma_2 = 7 / (478 pi h_M^2),  sigma_3 = 1 / (120 pi h_M^3)

    dW/dr   = sigma_d / h_M   * [ -5 (3 - s)^4 + 30 (2 - s)^4 - 75 (1 - s)^4 ]
    d2W/dr2 = sigma_d / h_M^2 * [ 20 (3 - s)^3 - 120 (2 - s)^3 + 300 (1 - s)^3 ]

Why it is here: under a constant (background) pressure the SPH pressure term is
a pair repulsion 2 p V^2 W(r), and the particle lattice it acts on is an
elastic solid whose shear moduli are the lattice sum's departure from the
kernel's integral (which no volume-preserving strain changes).  For the
quintic at h = 1.725 dx (2D) / 1.8 dx (3D) those moduli are 20-1000 x smaller
than the cubic spline's at 1.5 dx (scripts/lattice_shear_moduli.py;
docs/model.md, "Kernels"), so a background pressure stiffens a deformed
interface far less.

The radial argument ``r`` is a distance (r >= 0); ``W`` uses ``|r|`` so it is
even in ``r``.  Vector gradients follow from ``grad_i W_ij = (dW/dr)(r_ij)
(x_i - x_j) / r_ij``; :func:`pair_values` returns ``(dW/dr)/r`` for that.

Numba: every function here is ``@njit(cache=True, fastmath=False)``.  Inside
jitted code dispatch by the integer kernel id ``kid`` (see :data:`KERNELS`)
with :func:`w`, :func:`dwdr`, :func:`d2wdr2`.  An unknown ``kid`` or ``dim``
gives NaN from the scalar functions; :func:`pair_values` raises ValueError.

References
----------
J.J. Monaghan, Smoothed particle hydrodynamics, ARA&A 30 (1992) 543.
J.J. Monaghan, Smoothed particle hydrodynamics, Rep. Prog. Phys. 68 (2005) 1703.
H. Wendland, Piecewise polynomial, positive definite and compactly supported
radial functions of minimal degree, Adv. Comput. Math. 4 (1995) 389.
W. Dehnen & H. Aly, Improving convergence in smoothed particle hydrodynamics
simulations without pairing instability, MNRAS 425 (2012) 1068.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

__all__ = [
    "KernelInfo", "KERNELS", "get_kernel",
    "CUBIC_SPLINE", "WENDLAND_C2", "QUINTIC_SPLINE",
    "cubic_w", "cubic_dwdr", "cubic_d2wdr2", "cubic_norm",
    "wendland_c2_w", "wendland_c2_dwdr", "wendland_c2_d2wdr2", "wendland_c2_norm",
    "quintic_w", "quintic_dwdr", "quintic_d2wdr2", "quintic_norm",
    "w", "dwdr", "d2wdr2", "pair_values",
]

CUBIC_SPLINE = 0
WENDLAND_C2 = 1
QUINTIC_SPLINE = 2


@dataclass(frozen=True)
class KernelInfo:
    name: str
    kid: int        # integer id used for dispatch inside jitted code
    support: float  # support radius in units of h
    doc: str = ""


KERNELS: dict[str, KernelInfo] = {
    "cubic_spline": KernelInfo(
        "cubic_spline", CUBIC_SPLINE, 2.0,
        "Monaghan M4 cubic B-spline, support 2h (Monaghan 1992, 2005)"),
    "wendland_c2": KernelInfo(
        "wendland_c2", WENDLAND_C2, 2.0,
        "Wendland C2, support 2h; 1D: (1-q/2)^3(1.5q+1), 2D/3D: (1-q/2)^4(2q+1) "
        "(Wendland 1995; Dehnen & Aly 2012)"),
    "quintic_spline": KernelInfo(
        "quintic_spline", QUINTIC_SPLINE, 2.0,
        "quintic B-spline M6 written with support 2h (Morris's h_M = 2h/3; Morris, "
        "Fox & Zhu 1997): a lattice under a background pressure is far less elastic"),
}


def get_kernel(name: str) -> KernelInfo:
    """Look up a kernel by name; ValueError lists the valid names."""
    try:
        return KERNELS[name]
    except (KeyError, TypeError):
        raise ValueError(
            f"unknown kernel {name!r}; valid kernels: {', '.join(sorted(KERNELS))}"
        ) from None


# --------------------------------------------------------------------------
# cubic spline (M4)
# --------------------------------------------------------------------------
@njit(cache=True, fastmath=False)
def cubic_norm(h, dim):
    """Normalisation sigma_d of the cubic spline (NaN for a bad dim)."""
    if dim == 1:
        return 2.0 / (3.0 * h)
    elif dim == 2:
        return 10.0 / (7.0 * math.pi * h * h)
    elif dim == 3:
        return 1.0 / (math.pi * h * h * h)
    return np.nan


@njit(cache=True, fastmath=False)
def cubic_w(r, h, dim):
    q = abs(r) / h
    s = cubic_norm(h, dim)
    if q < 1.0:
        return s * (1.0 - 1.5 * q * q + 0.75 * q * q * q)
    elif q < 2.0:
        t = 2.0 - q
        return s * 0.25 * t * t * t
    return 0.0 * s


@njit(cache=True, fastmath=False)
def cubic_dwdr(r, h, dim):
    q = r / h
    s = cubic_norm(h, dim) / h
    if q < 1.0:
        return s * q * (-3.0 + 2.25 * q)
    elif q < 2.0:
        t = 2.0 - q
        return -0.75 * s * t * t
    return 0.0 * s


@njit(cache=True, fastmath=False)
def cubic_d2wdr2(r, h, dim):
    q = r / h
    s = cubic_norm(h, dim) / (h * h)
    if q < 1.0:
        return s * (-3.0 + 4.5 * q)
    elif q < 2.0:
        return 1.5 * s * (2.0 - q)
    return 0.0 * s


# --------------------------------------------------------------------------
# Wendland C2
# --------------------------------------------------------------------------
@njit(cache=True, fastmath=False)
def wendland_c2_norm(h, dim):
    """Normalisation sigma_d of Wendland C2 with support 2h (NaN for a bad dim)."""
    if dim == 1:
        return 5.0 / (8.0 * h)
    elif dim == 2:
        return 7.0 / (4.0 * math.pi * h * h)
    elif dim == 3:
        return 21.0 / (16.0 * math.pi * h * h * h)
    return np.nan


@njit(cache=True, fastmath=False)
def wendland_c2_w(r, h, dim):
    q = abs(r) / h
    s = wendland_c2_norm(h, dim)
    if q >= 2.0:
        return 0.0 * s
    t = 1.0 - 0.5 * q
    if dim == 1:
        return s * t * t * t * (1.5 * q + 1.0)
    t2 = t * t
    return s * t2 * t2 * (2.0 * q + 1.0)


@njit(cache=True, fastmath=False)
def wendland_c2_dwdr(r, h, dim):
    q = r / h
    s = wendland_c2_norm(h, dim) / h
    if q >= 2.0:
        return 0.0 * s
    t = 1.0 - 0.5 * q
    if dim == 1:
        return -3.0 * s * q * t * t
    return -5.0 * s * q * t * t * t


@njit(cache=True, fastmath=False)
def wendland_c2_d2wdr2(r, h, dim):
    q = r / h
    s = wendland_c2_norm(h, dim) / (h * h)
    if q >= 2.0:
        return 0.0 * s
    t = 1.0 - 0.5 * q
    if dim == 1:
        return -3.0 * s * t * (1.0 - 1.5 * q)
    return -5.0 * s * t * t * (1.0 - 2.0 * q)


# --------------------------------------------------------------------------
# quintic spline (M6), support 2h (Morris's h_M = 2h / 3)
# --------------------------------------------------------------------------
@njit(cache=True, fastmath=False)
def quintic_norm(h, dim):
    """Normalisation sigma_d of the quintic spline in terms of h_M = 2h/3 (NaN for a bad dim)."""
    hm = 2.0 * h / 3.0
    if dim == 1:
        return 1.0 / (120.0 * hm)
    elif dim == 2:
        return 7.0 / (478.0 * math.pi * hm * hm)
    elif dim == 3:
        return 1.0 / (120.0 * math.pi * hm * hm * hm)
    return np.nan


@njit(cache=True, fastmath=False)
def _quintic_terms(s):
    """The three bracket sums of W, dW/ds and d2W/ds2 at s = r / h_M."""
    a, b, c = 3.0 - s, 2.0 - s, 1.0 - s
    w = dw = d2 = 0.0
    if a > 0.0:
        a2 = a * a
        w += a2 * a2 * a
        dw -= 5.0 * a2 * a2
        d2 += 20.0 * a2 * a
    if b > 0.0:
        b2 = b * b
        w -= 6.0 * b2 * b2 * b
        dw += 30.0 * b2 * b2
        d2 -= 120.0 * b2 * b
    if c > 0.0:
        c2 = c * c
        w += 15.0 * c2 * c2 * c
        dw -= 75.0 * c2 * c2
        d2 += 300.0 * c2 * c
    return w, dw, d2


@njit(cache=True, fastmath=False)
def quintic_w(r, h, dim):
    q = abs(r) / h
    s = quintic_norm(h, dim)
    if q >= 2.0:  # (exactly 0 at the edge, whatever 1.5 q rounds to)
        return 0.0 * s
    return s * _quintic_terms(1.5 * q)[0]


@njit(cache=True, fastmath=False)
def quintic_dwdr(r, h, dim):
    q = r / h
    s = quintic_norm(h, dim) * 1.5 / h
    if q >= 2.0:
        return 0.0 * s
    return s * _quintic_terms(1.5 * q)[1]


@njit(cache=True, fastmath=False)
def quintic_d2wdr2(r, h, dim):
    q = r / h
    s = quintic_norm(h, dim) * 2.25 / (h * h)
    if q >= 2.0:
        return 0.0 * s
    return s * _quintic_terms(1.5 * q)[2]


# --------------------------------------------------------------------------
# dispatch by integer id (for jitted callers)
# --------------------------------------------------------------------------
@njit(cache=True, fastmath=False)
def w(kid, r, h, dim):
    """W(r, h) of kernel ``kid`` in ``dim`` dimensions."""
    if kid == CUBIC_SPLINE:
        return cubic_w(r, h, dim)
    elif kid == WENDLAND_C2:
        return wendland_c2_w(r, h, dim)
    elif kid == QUINTIC_SPLINE:
        return quintic_w(r, h, dim)
    return np.nan


@njit(cache=True, fastmath=False)
def dwdr(kid, r, h, dim):
    """dW/dr of kernel ``kid`` (r >= 0)."""
    if kid == CUBIC_SPLINE:
        return cubic_dwdr(r, h, dim)
    elif kid == WENDLAND_C2:
        return wendland_c2_dwdr(r, h, dim)
    elif kid == QUINTIC_SPLINE:
        return quintic_dwdr(r, h, dim)
    return np.nan


@njit(cache=True, fastmath=False)
def d2wdr2(kid, r, h, dim):
    """d2W/dr2 of kernel ``kid`` (r >= 0)."""
    if kid == CUBIC_SPLINE:
        return cubic_d2wdr2(r, h, dim)
    elif kid == WENDLAND_C2:
        return wendland_c2_d2wdr2(r, h, dim)
    elif kid == QUINTIC_SPLINE:
        return quintic_d2wdr2(r, h, dim)
    return np.nan


@njit(cache=True, fastmath=False)
def pair_values(kid, dim, h, x, offsets, nbr, n_query):
    """Kernel values for every pair of a CSR neighbour list.

    For query ``i`` in ``[0, n_query)`` and pair ``k`` in
    ``[offsets[i], offsets[i+1])`` with ``j = nbr[k]`` and
    ``r = |x_i - x_j|`` (first ``dim`` columns of ``x``) returns float64
    arrays of length ``len(nbr)``::

        w[k]  = W(r)
        f[k]  = (dW/dr)(r) / r      (0 when r == 0), so grad_i W_ij = f[k] (x_i - x_j)
        d2[k] = (d2W/dr2)(r)

    Pairs with r >= 2h give 0.  Entries of ``nbr`` not covered by
    ``offsets[0]..offsets[n_query]`` are left 0.
    """
    if kid != CUBIC_SPLINE and kid != WENDLAND_C2 and kid != QUINTIC_SPLINE:
        raise ValueError("pair_values: unknown kernel id")
    if dim < 1 or dim > 3 or x.shape[1] < dim:
        raise ValueError("pair_values: dim must be 1, 2 or 3 and <= x.shape[1]")
    npair = nbr.shape[0]
    wv = np.zeros(npair, dtype=np.float64)
    fv = np.zeros(npair, dtype=np.float64)
    d2v = np.zeros(npair, dtype=np.float64)
    for i in range(n_query):
        for k in range(offsets[i], offsets[i + 1]):
            j = nbr[k]
            r2 = 0.0
            for d in range(dim):
                dx = x[i, d] - x[j, d]
                r2 += dx * dx
            r = math.sqrt(r2)
            wv[k] = w(kid, r, h, dim)
            if r > 0.0:
                fv[k] = dwdr(kid, r, h, dim) / r
            d2v[k] = d2wdr2(kid, r, h, dim)
    return wv, fv, d2v


@njit(cache=True, fastmath=False)
def pair_wf(kid, dim, h, x, offsets, nbr, n_query):
    """W and W'(r)/r for every pair (see pair_values), without d2W/dr2.

    The hot path of the WCSPH step: normalisation constants are computed
    once per call instead of once per pair, and the kernel branch is taken
    outside the pair loop.
    """
    if dim < 1 or dim > 3 or x.shape[1] < dim:
        raise ValueError("pair_wf: dim must be 1, 2 or 3 and <= x.shape[1]")
    npair = nbr.shape[0]
    wv = np.empty(npair, dtype=np.float64)
    fv = np.empty(npair, dtype=np.float64)
    pair_wf_into(kid, dim, h, x, offsets, nbr, n_query, wv, fv)
    return wv, fv


@njit(cache=True, fastmath=False)
def pair_wf_into(kid, dim, h, x, offsets, nbr, n_query, wv, fv):
    """pair_wf writing into caller-owned arrays (len >= len(nbr)), so the hot
    loop does not allocate (and page-fault) two large arrays per evaluation.

    One loop per kernel, each free of data-dependent branches: the piecewise
    polynomials are written with clamped brackets max(b - q, 0)^n, which are 0
    beyond each joint and at the support (so r >= 2h gives exactly 0, as the
    piecewise forms do; the cubic spline computes its two pieces and selects
    one), and W'(r) / r uses max(r, tiny) since W'(0) = 0 for all three.  Each loop keeps the operation order of the branching pass it
    replaced (values identical to the bit).  About 1.25 x faster than
    branching per pair on the 3D lattice, where ~30 % of the listed pairs (the
    skin) lie beyond the support and the branches mispredict; no gain in 2D
    (scripts/bench_kernel_pass.py, docs/benchmarks.md)."""
    if kid == CUBIC_SPLINE:
        _wf_cubic(cubic_norm(h, dim), dim, h, x, offsets, nbr, n_query, wv, fv)
    elif kid == WENDLAND_C2:
        _wf_wendland(wendland_c2_norm(h, dim), dim, h, x, offsets, nbr, n_query, wv, fv)
    elif kid == QUINTIC_SPLINE:
        _wf_quintic(quintic_norm(h, dim), dim, h, x, offsets, nbr, n_query, wv, fv)
    else:
        raise ValueError("pair_wf: unknown kernel id")


@njit(cache=True, fastmath=False, inline="always")
def _pair_r(x, i, j, dim):
    r2 = 0.0
    for d in range(dim):
        dx = x[i, d] - x[j, d]
        r2 += dx * dx
    return math.sqrt(r2)


@njit(cache=True, fastmath=False)
def _wf_cubic(s, dim, h, x, offsets, nbr, n_query, wv, fv):
    # Both pieces computed, one selected (a select, not a jump); the inner piece in its
    # own polynomial, whose W'/q has no cancellation as q -> 0.  Each piece is written
    # in the operation order of the branching pass it replaced, so the values are the
    # same to the bit: some cases amplify round-off (the second-derivative Laplacian's
    # relaxed slab profile: max |C - tanh| 0.137 or 0.212 with a 1e-16 change in W'/r;
    # the 1000:1 bubble at rest's peak air speed over 20,000 steps), and their tests were
    # measured on these values.
    inv_h = 1.0 / h
    sd = s * inv_h
    for i in range(n_query):
        for k in range(offsets[i], offsets[i + 1]):
            r = _pair_r(x, i, nbr[k], dim)
            q = r * inv_h
            u = max(2.0 - q, 0.0)
            inner = q < 1.0
            w_in = s * (1.0 - 1.5 * q * q + 0.75 * q * q * q)
            w_out = s * 0.25 * u * u * u
            dw_in = sd * (-3.0 * q + 2.25 * q * q)
            dw_out = -0.75 * sd * u * u
            wv[k] = w_in if inner else w_out
            fv[k] = (dw_in if inner else dw_out) / max(r, 1e-300)


@njit(cache=True, fastmath=False)
def _wf_wendland(s, dim, h, x, offsets, nbr, n_query, wv, fv):
    inv_h = 1.0 / h
    sd = s * inv_h
    for i in range(n_query):
        for k in range(offsets[i], offsets[i + 1]):
            r = _pair_r(x, i, nbr[k], dim)
            q = r * inv_h
            t = max(1.0 - 0.5 * q, 0.0)
            if dim == 1:  # (loop-invariant: hoisted by the compiler)
                wv[k] = s * t * t * t * (1.5 * q + 1.0)
                dw = -3.0 * sd * q * t * t
            else:
                t2 = t * t
                wv[k] = s * t2 * t2 * (2.0 * q + 1.0)
                dw = -5.0 * sd * q * t2 * t
            fv[k] = dw / max(r, 1e-300)


@njit(cache=True, fastmath=False)
def _wf_quintic(s, dim, h, x, offsets, nbr, n_query, wv, fv):
    # _quintic_terms at t = 1.5 q with the three brackets clamped at 0, summed in its order
    # (a clamped bracket adds an exact 0), so the values are the scalar functions' to the bit.
    inv_h = 1.0 / h
    sd = s * inv_h
    for i in range(n_query):
        for k in range(offsets[i], offsets[i + 1]):
            r = _pair_r(x, i, nbr[k], dim)
            t = 1.5 * (r * inv_h)
            a = max(3.0 - t, 0.0)
            b = max(2.0 - t, 0.0)
            c = max(1.0 - t, 0.0)
            a2, b2, c2 = a * a, b * b, c * c
            wq = a2 * a2 * a
            wq -= 6.0 * b2 * b2 * b
            wq += 15.0 * c2 * c2 * c
            dwq = -(5.0 * a2 * a2)
            dwq += 30.0 * b2 * b2
            dwq -= 75.0 * c2 * c2
            wv[k] = s * wq
            fv[k] = 1.5 * sd * dwq / max(r, 1e-300)
