r"""Diffuse interface: the Cahn-Hilliard model of DI-SPH (paper §2.2, Eq. 14-25).

Only built when ``interface.model: diffuse``; with ``none`` or ``csf`` nothing
here is imported into a step, no field is allocated and no halo field is sent.

Order parameter C in [-1, 1] (+1: ``interface.liquid``, -1: the other phase),
carried by every fluid particle and transported by the Cahn-Hilliard equation.
With the free energy f(C) = beta/4 (C^2 - 1)^2 and gradient energy
kappa/2 |grad C|^2 (DESIGN.md §3):

    phi   = beta (C^3 - C) - kappa lap C                  (paper Eq. 14-15)   (1)
    dC/dt = M lap phi                                     (paper Eq. 16-17)   (2)
    kappa = 3 sigma eps / (2 sqrt 2),  beta = 3 sigma / (2 sqrt 2 eps)

eps is the interface width (the equilibrium profile is tanh(x / (sqrt 2 eps))),
sigma the surface tension, M the mobility.

SPH Laplacians (``interface.laplacian``), both in the difference form
lap f_i = sum_j V_j (f_j - f_i) g_ij with a pair weight g_ij = g_ji:

    second_derivative  g = W''(r) + (d - 1) W'(r) / r   (the kernel Laplacian;
                       the paper's Eq. 15/17 "d2W/dr2 / |r|" read as such: as
                       printed it is not dimensionally a Laplacian)
    brookshaw          g = -2 W'(r) / r * r^2 / (r^2 + eta^2), eta^2 = 0.01 h^2
                       (Brookshaw 1985, Morris 1997: first derivative only,
                       g >= 0 everywhere, so the operator is negative
                       semi-definite on any particle set)

Transport (2) is written with the symmetric pair volume V_ij = (V_i + V_j) / 2:

    dC_i/dt = M sum_j V_ij (phi_j - phi_i) g_ij                            (3)

so sum_i dC_i/dt = 0 pair by pair: the sum of C is conserved to round-off
(the issue's 1e-10) on any rank count.  Walls are left out of (3): no flux of
phi through a wall (paper Eq. 22).

Capillary force (``interface.form``):

    stress     the Korteweg stress of the free energy, the momentum-conserving
               pairwise form of paper Eq. 18-20 (-C grad phi = div Pi + grad q):
                   Pi_i = kappa (|grad C_i|^2 / d I - grad C_i grad C_i)      (4)
                   m_i dv_i/dt += sum_j (V_i^2 Pi_i + V_j^2 Pi_j) . grad_i W_ij
               the same pair loop as the CSF stress form (csf.stress_force);
               across a flat interface kappa int |grad C|^2 dx = sigma.
    potential  paper Eq. 18 itself, a_i = -C_i grad phi_i / rho_i with the
               difference gradient of phi: a body force, not momentum-conserving,
               but exactly zero where phi is uniform, which is the discrete
               Cahn-Hilliard equilibrium (L phi = 0 with the Brookshaw weights
               g >= 0 on a connected set): no spurious currents at rest.  The
               EOS pressure p then carries no Laplace jump; the physical
               pressure is P = p + C phi (-C grad phi = phi grad C - grad(C phi)),
               whose jump is Delta C phi_0 = sigma kappa at equilibrium.

grad C_i = sum_j V_j (C_j - C_i) grad_i W_ij (difference form, exactly 0 in a
uniform region), walls included with their wetting colour:

Walls (paper Eq. 23, Jacqmin 2000): the wall energy f_w(C) = -sigma cos(theta)
C (3 - C^2) / 4 gives the natural condition kappa grad C . nu = (3/4) sigma
cos(theta) (1 - C^2) (nu: out of the fluid, into the wall).  A wall particle
takes the kernel-weighted mean colour Cbar of its fluid neighbours plus that
gradient over its distance d to their weighted centroid:

    C_w = Cbar + d cos(theta) (1 - Cbar^2) / (sqrt 2 eps)                   (5)

theta = 90 degrees (the default) is the no-flux condition on C itself.

All loops are @njit(cache=True, fastmath=False), free of MPI and I/O.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..kernels.smoothing import d2wdr2

LAPLACIANS = ("brookshaw", "second_derivative")
FORCES = ("stress", "potential")
ETA2_FACTOR = 0.01  # eta^2 = 0.01 h^2 in the Brookshaw weight (Morris 1997)


def coefficients(sigma: float, eps: float) -> tuple[float, float]:
    """(kappa, beta) of the free energy from the surface tension and the width."""
    s = 3.0 / (2.0 * math.sqrt(2.0))
    return s * sigma * eps, s * sigma / eps


def planar_tension_ratio(kid: int, dim: int, h: float, dx: float, eps: float, form: int) -> float:
    """sigma_h / sigma (planar_equilibrium)."""
    return planar_equilibrium(kid, dim, h, dx, eps, form)[2]


def planar_equilibrium(kid: int, dim: int, h: float, dx: float, eps: float, form: int):
    """(X, C, sigma_h / sigma): the lattice planes' positions X (units of dx, C odd about
    X = 0), their colour C at the discrete flat-interface equilibrium, and its tension
    against sigma.  sigma_h / sigma: the tension kappa sum |grad C|^2 dx of the *discrete* planar
    equilibrium profile, on the scene's lattice (spacing dx) with the SPH gradient and
    Laplacian of this module, against the sigma that kappa and beta were built from.

    Why: the SPH operators smooth a profile only a few dx wide.  The gradient's smoothing
    lowers int |grad C|^2; the Laplacian's makes the equilibrium profile a little steeper
    than tanh, which gives part of it back.  Net (quintic spline, h = 1.725 dx, 2D,
    Brookshaw): 0.864 / 0.940 / 0.968 at eps = 1 / 1.5 / 2 dx, and the static drop's
    Laplace jump and deformation stiffness come out low by the same factor
    (docs/validation.md, "Session 18").  The interface-normal direction hardly matters
    (lattice axis against diagonal: < 1e-4 at eps >= 1.5 dx, 0.6 % at eps = dx), so the
    normal is a lattice axis.

    The plane problem is one-dimensional: the lattice's neighbour offsets are summed
    over the directions along the interface into 1D stencils of the gradient and of the
    Laplacian, and phi = beta (C^3 - C) - kappa lap C = 0 (equilibrium of a flat
    interface, C -> +-1 far away) is solved by Newton's method from the tanh profile.
    Pure numpy, once per run (no MPI)."""
    from ..kernels.smoothing import KERNELS, dwdr

    support = next(k.support for k in KERNELS.values() if k.kid == kid) * h / dx
    hh = h / dx  # (lengths in units of dx: the ratio is scale-free)
    e = eps / dx
    m = int(math.ceil(support))
    ax = np.arange(-m, m + 1)
    grids = np.meshgrid(*([ax] * dim), indexing="ij")
    offs = np.stack([g.ravel() for g in grids], axis=1).astype(float)
    r = np.sqrt((offs ** 2).sum(axis=1))
    keep = (r > 0.0) & (r < support)
    offs, r = offs[keep], r[keep]
    eta2 = ETA2_FACTOR * hh * hh
    fk = np.array([dwdr(kid, ri, hh, dim) / ri for ri in r])
    lap_w = np.array([_pair_weight(form, kid, ri * ri, fki, hh, dim, eta2) for ri, fki in zip(r, fk)])
    d = offs[:, 0].astype(np.int64)  # x_i - x_j along the normal, in dx
    grad_st = np.zeros(2 * m + 1)
    lap_st = np.zeros(2 * m + 1)
    np.add.at(grad_st, d + m, fk * offs[:, 0])
    np.add.at(lap_st, d + m, lap_w)
    # the grid: 12 widths and four supports on either side (the bulk values are reached
    # to round-off well inside), symmetric about X = 0; at most 2 x 400 + 1 points (dense
    # solves of ~1 s: eps up to ~30 dx is whole, a wider profile is cut where it is
    # nearly flat: at 40 dx the cut grid gives 1.005, where the whole would give ~1)
    n = min(400, int(math.ceil(12.0 * e + 4.0 * support)))
    X = np.arange(-n, n + 1, dtype=float)
    N = X.size
    G = np.zeros((N, N))
    L = np.zeros((N, N))
    rows = np.arange(N)
    for k in range(2 * m + 1):
        j = np.clip(rows - (k - m), 0, N - 1)  # (clamped: the bulk continues past the ends)
        np.add.at(G, (rows, j), grad_st[k])
        np.add.at(G, (rows, rows), -grad_st[k])
        np.add.at(L, (rows, j), lap_st[k])
        np.add.at(L, (rows, rows), -lap_st[k])
    kappa, beta = coefficients(1.0, e)
    C = np.tanh(X / (math.sqrt(2.0) * e))
    for _ in range(100):
        res = beta * (C ** 3 - C) - kappa * (L @ C)
        if np.abs(res).max() < 1e-12 * beta:  # (the step is no test: see below)
            break
        step = np.linalg.solve(np.diag(beta * (3.0 * C * C - 1.0)) - kappa * L, -res)
        # keep C odd about the lattice point X = 0: the lattice pins the profile only
        # weakly, and its near-zero translation mode takes the round-off of the solve
        C = 0.5 * ((C + step) - (C + step)[::-1])
    else:
        raise RuntimeError(f"planar Cahn-Hilliard equilibrium did not converge (eps = {e:g} dx)")
    g = G @ C
    return X, C, float(kappa * (g * g).sum())


def laplacian_id(name: str) -> int:
    return LAPLACIANS.index(name)


@njit(cache=True, fastmath=False)
def _pair_weight(form, kid, r2, fk, h, dim, eta2):
    """g_ij of the Laplacian (module docstring); fk = W'(r) / r."""
    if form == 0:
        return -2.0 * fk * r2 / (r2 + eta2)
    r = math.sqrt(r2)
    return d2wdr2(kid, r, h, dim) + (dim - 1) * fk


@njit(cache=True, fastmath=False)
def colour_derivatives(n_query, offsets, nbr, f, x, kind, C, vol, kid, h, dim, form, lap_out, grad_out):
    """lap C and grad C of the fluid particles i < n_query (walls with their colour (5))."""
    eta2 = ETA2_FACTOR * h * h
    for i in range(n_query):
        lap_out[i] = 0.0
        for d in range(dim):
            grad_out[i, d] = 0.0
        ci = C[i]
        if kind[i] != 0:
            # a wall: grad C of its wetting colour (fluid and wall neighbours), for its
            # Korteweg stress in the force's pair sum (stress form); no lap C
            g0 = 0.0
            g1 = 0.0
            g2 = 0.0
            for k in range(offsets[i], offsets[i + 1]):
                j = nbr[k]
                fk = f[k]
                if fk == 0.0:
                    continue
                s = vol[j] * (C[j] - ci) * fk
                g0 += s * (x[i, 0] - x[j, 0])
                if dim > 1:
                    g1 += s * (x[i, 1] - x[j, 1])
                if dim > 2:
                    g2 += s * (x[i, 2] - x[j, 2])
            grad_out[i, 0] = g0
            if dim > 1:
                grad_out[i, 1] = g1
            if dim > 2:
                grad_out[i, 2] = g2
            continue
        lap = 0.0
        g0 = 0.0
        g1 = 0.0
        g2 = 0.0
        for k in range(offsets[i], offsets[i + 1]):
            j = nbr[k]
            fk = f[k]
            if fk == 0.0:
                continue
            dc = C[j] - ci
            if dc == 0.0:
                continue
            x0 = x[i, 0] - x[j, 0]
            x1 = x[i, 1] - x[j, 1] if dim > 1 else 0.0
            x2 = x[i, 2] - x[j, 2] if dim > 2 else 0.0
            r2 = x0 * x0 + x1 * x1 + x2 * x2
            vj = vol[j]
            lap += vj * dc * _pair_weight(form, kid, r2, fk, h, dim, eta2)
            s = vj * dc * fk
            g0 += s * x0
            g1 += s * x1
            g2 += s * x2
        lap_out[i] = lap
        grad_out[i, 0] = g0
        if dim > 1:
            grad_out[i, 1] = g1
        if dim > 2:
            grad_out[i, 2] = g2


@njit(cache=True, fastmath=False)
def chemical_potential(n_query, kind, C, lapC, beta, kappa, phi_out):
    """Eq. (1) for fluid particles; walls get 0 (they take no part in the transport)."""
    for i in range(n_query):
        if kind[i] != 0:
            phi_out[i] = 0.0
            continue
        c = C[i]
        phi_out[i] = beta * (c * c * c - c) - kappa * lapC[i]


@njit(cache=True, fastmath=False)
def transport(n_query, offsets, nbr, f, x, kind, phi, vol, kid, h, dim, form, M, dC_out):
    """Eq. (3): dC/dt of the fluid particles i < n_query.  Returns the largest
    Gershgorin radius sum_j V_ij |g_ij| of the Laplacian (for the time-step limit).
    (The solver uses force_and_transport in a step and the frozen-particle weights of
    laplacian_weights otherwise; this pair form is their reference in the tests.)"""
    eta2 = ETA2_FACTOR * h * h
    lam = 0.0
    for i in range(n_query):
        dC_out[i] = 0.0
        if kind[i] != 0:
            continue
        pi = phi[i]
        vi = vol[i]
        acc = 0.0
        rad = 0.0
        for k in range(offsets[i], offsets[i + 1]):
            j = nbr[k]
            fk = f[k]
            if fk == 0.0 or kind[j] != 0:
                continue
            x0 = x[i, 0] - x[j, 0]
            x1 = x[i, 1] - x[j, 1] if dim > 1 else 0.0
            x2 = x[i, 2] - x[j, 2] if dim > 2 else 0.0
            r2 = x0 * x0 + x1 * x1 + x2 * x2
            gv = 0.5 * (vi + vol[j]) * _pair_weight(form, kid, r2, fk, h, dim, eta2)
            acc += gv * (phi[j] - pi)
            rad += abs(gv)
        dC_out[i] = M * acc
        if rad > lam:
            lam = rad
    return lam


@njit(cache=True, fastmath=False)
def laplacian_weights(n_query, offsets, nbr, f, x, kind, vol, kid, h, dim, form, off_out, nbr_out, a_out, b_out):
    """The pairs and weights of the two Laplacians of the Cahn-Hilliard step on frozen
    particles, compacted to the fluid particles' pairs inside the kernel support (the
    sub-cycled step reuses them for all its sub-steps; the neighbour list also holds
    the skin's pairs, which carry no weight):
    a_k = V_j g_ij, lap C as colour_derivatives (walls included with their colour);
    b_k = (V_i + V_j)/2 g_ij, the transport's symmetric weight (0 for a wall j).
    off_out (n_query + 1) and nbr_out index them like offsets / nbr.  Returns the
    largest Gershgorin radius sum_k |b_k| (as transport does)."""
    eta2 = ETA2_FACTOR * h * h
    lam = 0.0
    n = 0
    off_out[0] = 0
    for i in range(n_query):
        if kind[i] == 0:
            vi = vol[i]
            rad = 0.0
            for k in range(offsets[i], offsets[i + 1]):
                fk = f[k]
                if fk == 0.0:
                    continue
                j = nbr[k]
                x0 = x[i, 0] - x[j, 0]
                x1 = x[i, 1] - x[j, 1] if dim > 1 else 0.0
                x2 = x[i, 2] - x[j, 2] if dim > 2 else 0.0
                g = _pair_weight(form, kid, x0 * x0 + x1 * x1 + x2 * x2, fk, h, dim, eta2)
                nbr_out[n] = j
                a_out[n] = vol[j] * g
                if kind[j] == 0:
                    gv = 0.5 * (vi + vol[j]) * g
                    b_out[n] = gv
                    rad += abs(gv)
                else:
                    b_out[n] = 0.0
                n += 1
            if rad > lam:
                lam = rad
        off_out[i + 1] = n
    return lam


@njit(cache=True, fastmath=False)
def weighted_laplacian(n_query, offsets, nbr, kind, u, wts, scale, out):
    """out_i = scale sum_k wts_k (u_j - u_i) for the fluid particles i < n_query (0 for walls)."""
    for i in range(n_query):
        if kind[i] != 0:
            out[i] = 0.0
            continue
        ui = u[i]
        acc = 0.0
        for k in range(offsets[i], offsets[i + 1]):
            acc += wts[k] * (u[nbr[k]] - ui)
        out[i] = scale * acc


@njit(cache=True, fastmath=False)
def force_and_transport(n_query, offsets, nbr, f, x, kind, m, q, C, phi, rho, vol, kid, h, dim, form,
                        stress, M, a_out, dC_out, wall_mirror=False):
    """The capillary force (stress: Eq. (4) with q = V^2 Pi from csf.volume_stress with
    per_length=False; else the
    potential form -C grad phi / rho) added to a_out, and dC/dt of Eq. (3), in one pass
    over the pairs (the stress sum of csf.stress_force and the sum of transport).
    wall_mirror (stress form, interface.wall_stress: mirror): a wall neighbour j enters
    the stress sum with q_i in place of q_j.  Returns the largest Gershgorin radius of
    the Laplacian."""
    eta2 = ETA2_FACTOR * h * h
    lam = 0.0
    for i in range(n_query):
        dC_out[i] = 0.0
        if kind[i] != 0:
            continue
        pi = phi[i]
        vi = vol[i]
        acc0 = 0.0
        acc1 = 0.0
        acc2 = 0.0
        ch = 0.0
        rad = 0.0
        for k in range(offsets[i], offsets[i + 1]):
            j = nbr[k]
            fk = f[k]
            if fk == 0.0:
                continue
            x0 = x[i, 0] - x[j, 0]
            x1 = x[i, 1] - x[j, 1] if dim > 1 else 0.0
            x2 = x[i, 2] - x[j, 2] if dim > 2 else 0.0
            g0 = fk * x0
            g1 = fk * x1
            g2 = fk * x2
            if kind[j] != 0:
                # a wall neighbour: its Korteweg stress (stress form) closes the kernel
                # support at the wall; no transport through it, no phi (potential form).
                # wall_mirror: the fluid particle's own stress closes it instead (q_j := q_i)
                if stress and wall_mirror:
                    acc0 += 2.0 * (q[i, 0, 0] * g0 + q[i, 0, 1] * g1 + q[i, 0, 2] * g2)
                    acc1 += 2.0 * (q[i, 1, 0] * g0 + q[i, 1, 1] * g1 + q[i, 1, 2] * g2)
                    acc2 += 2.0 * (q[i, 2, 0] * g0 + q[i, 2, 1] * g1 + q[i, 2, 2] * g2)
                elif stress:
                    acc0 += (q[i, 0, 0] + q[j, 0, 0]) * g0 + (q[i, 0, 1] + q[j, 0, 1]) * g1 + (q[i, 0, 2] + q[j, 0, 2]) * g2
                    acc1 += (q[i, 1, 0] + q[j, 1, 0]) * g0 + (q[i, 1, 1] + q[j, 1, 1]) * g1 + (q[i, 1, 2] + q[j, 1, 2]) * g2
                    acc2 += (q[i, 2, 0] + q[j, 2, 0]) * g0 + (q[i, 2, 1] + q[j, 2, 1]) * g1 + (q[i, 2, 2] + q[j, 2, 2]) * g2
                continue
            dphi = phi[j] - pi
            if stress:
                acc0 += (q[i, 0, 0] + q[j, 0, 0]) * g0 + (q[i, 0, 1] + q[j, 0, 1]) * g1 + (q[i, 0, 2] + q[j, 0, 2]) * g2
                acc1 += (q[i, 1, 0] + q[j, 1, 0]) * g0 + (q[i, 1, 1] + q[j, 1, 1]) * g1 + (q[i, 1, 2] + q[j, 1, 2]) * g2
                acc2 += (q[i, 2, 0] + q[j, 2, 0]) * g0 + (q[i, 2, 1] + q[j, 2, 1]) * g1 + (q[i, 2, 2] + q[j, 2, 2]) * g2
            else:
                s = vol[j] * dphi
                acc0 += s * g0
                acc1 += s * g1
                acc2 += s * g2
            r2 = x0 * x0 + x1 * x1 + x2 * x2
            gv = 0.5 * (vi + vol[j]) * _pair_weight(form, kid, r2, fk, h, dim, eta2)
            ch += gv * dphi
            rad += abs(gv)
        dC_out[i] = M * ch
        if rad > lam:
            lam = rad
        c = 1.0 / m[i] if stress else -C[i] / rho[i]
        a_out[i, 0] += acc0 * c
        if dim > 1:
            a_out[i, 1] += acc1 * c
        if dim > 2:
            a_out[i, 2] += acc2 * c
    return lam


@njit(cache=True, fastmath=False)
def wall_colour(n_query, offsets, nbr, w, x, kind, C, cos_theta, eps, dim, C_out):
    """Eq. (5): colour of the wall particles i < n_query from their fluid neighbours.
    A wall with no fluid neighbour keeps its colour."""
    inv = cos_theta / (math.sqrt(2.0) * eps)
    for i in range(n_query):
        if kind[i] == 0:
            continue
        sw = 0.0
        sc = 0.0
        s0 = 0.0
        s1 = 0.0
        s2 = 0.0
        for k in range(offsets[i], offsets[i + 1]):
            j = nbr[k]
            if kind[j] != 0:
                continue
            wk = w[k]
            if wk == 0.0:
                continue
            sw += wk
            sc += wk * C[j]
            s0 += wk * x[j, 0]
            if dim > 1:
                s1 += wk * x[j, 1]
            if dim > 2:
                s2 += wk * x[j, 2]
        if sw == 0.0:
            continue
        cbar = sc / sw
        d0 = x[i, 0] - s0 / sw
        d1 = x[i, 1] - s1 / sw if dim > 1 else 0.0
        d2 = x[i, 2] - s2 / sw if dim > 2 else 0.0
        d = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        c = cbar + d * inv * (1.0 - cbar * cbar)
        if c > 1.0:
            c = 1.0
        elif c < -1.0:
            c = -1.0
        C_out[i] = c


@njit(cache=True, fastmath=False)
def mixture_viscosity(n_all, kind, phase, C, mu_liquid, mu_gas, liquid, mu_out, shift=0.0):
    """Paper Eq. 25 with the DI colour (gas C = -1):
    1 / mu = (1 + c) / 2 / mu_liquid + (1 - c) / 2 / mu_gas, c = C - shift clipped to
    [-1, 1].  shift: the bulk colour's equilibrium shift of the fresh start
    (interface.equilibrium_start), so that the bulk phases, at +-1 + shift, take their
    own viscosities (the harmonic rule is steep next to the liquid: at the 1000:1
    bubble's shift -0.058 the water at C = 0.942 would get 0.39 mu_water).
    Walls get the viscosity of their phase."""
    for i in range(n_all):
        if kind[i] != 0:
            mu_out[i] = mu_liquid if phase[i] == liquid else mu_gas
            continue
        c = C[i] - shift
        if c > 1.0:
            c = 1.0
        elif c < -1.0:
            c = -1.0
        if mu_liquid == 0.0 or mu_gas == 0.0:
            mu_out[i] = 0.5 * (1.0 + c) * mu_liquid + 0.5 * (1.0 - c) * mu_gas
        else:
            mu_out[i] = 1.0 / (0.5 * (1.0 + c) / mu_liquid + 0.5 * (1.0 - c) / mu_gas)


def time_step_limit(M: float, beta: float, kappa: float, lam: float, factor: float) -> float:
    """Explicit Cahn-Hilliard limit.  The linearised operator of (1)-(3) is
    M (beta (3 C^2 - 1) L - kappa L^2) with L the SPH Laplacian, whose
    eigenvalues lie in [-2 lam, 0] (Gershgorin, lam from transport()): the
    largest rate is M (4 beta lam + 4 kappa lam^2) (bulk, 3 C^2 - 1 = 2) and
    the midpoint rule is stable for dt * rate <= 2; factor is the safety."""
    rate = M * (4.0 * beta * lam + 4.0 * kappa * lam * lam)
    return factor * 2.0 / rate if rate > 0.0 else math.inf
