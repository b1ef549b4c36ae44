"""Momentum equation: pressure gradient, viscous stress, artificial viscosity.

Inter-particle-averaged multi-phase form (Hu & Adams 2006; Adami, Hu & Adams
2012/2013), which reduces to the paper's Eq. 5 for one phase and equal masses
and stays stable at density ratio 1000:

    m_i dv_i/dt = sum_j (V_i^2 + V_j^2) [ -p~_ij grad W_ij + eta~_ij (v_i - v_j) W'_ij / r_ij ]

    p~_ij = (rho_j p_i + rho_i p_j) / (rho_i + rho_j)     (density-weighted pressure)
    eta~_ij = 2 eta_i eta_j / (eta_i + eta_j)             (harmonic viscosity)

The viscous part (``viscosity.form``):

* ``morris`` (what the default ``auto`` takes unless the phases' viscosities differ
  at similar densities): Morris, Fox & Zhu (1997), the term above; with equal
  volumes sum_j m_j (mu_i + mu_j) x_ij . grad W / (rho_i rho_j r^2) v_ij.  By a
  Taylor expansion (grad_i W = F r, sum_j V_j F r_a r_b -> -delta_ab) it
  approximates div(eta grad v): right for one fluid, but where the viscosity
  varies it lacks grad(eta) . (grad v)^T, the part of div(eta (grad v +
  grad v^T)) that makes the tangential traction continuous at an interface
  whose normal velocity varies along it (a drop's internal circulation).
  At a viscosity ratio of 1 the missing term vanishes.
* ``full``: the central-pair form of Espanol & Revenga (2003),

      m_i dv_i/dt = sum_j (V_i^2 + V_j^2) eta~_ij (d + 2) (x_ij . v_ij) x_ij W'_ij / r_ij^3,

  which the same expansion (sum_j V_j F r_a r_b r_c r_d / r^2 ->
  -(d_ab d_cd + d_ac d_bd + d_ad d_bc) / (d + 2)) turns into
  div(eta (grad v + grad v^T)) + grad(eta div v), variable eta included.  The
  extra grad(eta div v) is a bulk viscosity on the weakly compressible
  (O(Ma^2)) dilatation.  Pair forces along x_ij: angular momentum is
  conserved too.  The factor d + 2 is the continuum value of the ratio of
  the kernel's second to fourth gradient moments; on a lattice with the
  compact supports used here the discrete fourth moment is short of it
  (Wendland C2, h = 1.3 dx: 0.81 of it in 2D, 0.87 in 3D; cubic spline,
  h = 1.5 dx: 0.95 / 0.97), which would lower the viscosity by as much, so the
  factor is the ratio of the two discrete moments: per particle, of its own
  neighbours (:func:`full_form_factors`, the pair taking the mean of its two
  particles' factors), so the full form has the Morris form's viscosity in a
  uniform fluid whether the particles sit on a lattice or not (a single
  lattice value, :func:`full_form_factor`, made the channel of the
  Poiseuille drop 2.4 % slow once the particles had left the lattice, the
  continuum d + 2 2.0 % fast: docs/validation.md).  Wall
neighbours enter with their extrapolated pressure and velocity (psph.physics
.walls); free-slip walls exert no shear.  The optional Monaghan artificial
viscosity (paper Eq. 7) is  -sum_j m_j Pi_ij grad W_ij  with
Pi_ij = -alpha h c_ij mu_ij / rho_ij,  mu_ij = v_ij . x_ij / (r^2 + 0.01 h^2)
for approaching pairs.  Body force g is added per unit mass.
"""
import math

import numpy as np
from numba import njit

from ..kernels import smoothing


def full_form_factor(kid: int, h_over_dx: float, dim: int) -> float:
    """The `full` form's factor: second over fourth moment of the kernel gradient on
    the cubic lattice of spacing 1 (continuum limit d + 2, module docstring),
    -sum F x^2  /  -sum F x^2 y^2 / r^2  over the lattice neighbours, F = W'/r."""
    if dim < 2:
        return dim + 2.0
    h = float(h_over_dx)
    n = int(math.ceil(2.0 * h)) + 1
    g = np.arange(-n, n + 1, dtype=float)
    X = np.stack(np.meshgrid(*([g] * dim), indexing="ij"), axis=-1).reshape(-1, dim)
    r = np.sqrt((X ** 2).sum(axis=1))
    X, r = X[r > 0], r[r > 0]
    F = np.array([smoothing.dwdr(kid, float(ri), h, dim) for ri in r]) / r
    m2 = -(F * X[:, 0] ** 2).sum()
    m4 = -(F * X[:, 0] ** 2 * X[:, 1] ** 2 / r ** 2).sum()
    return float(m2 / m4)


@njit(cache=True, fastmath=False)
def full_form_factors(n_query, offsets, nbr, f, x, vol, kind, dim, k_default, k_out):
    """The full form's factor of each fluid particle i < n_query: its second over its
    fourth moment of the kernel gradient (isotropic contractions),
    m2 = -sum V_j F r^2 / d,  m4 = -sum V_j F (r^2 - sum_a x_a^4 / r^2) / (d (d - 1)),
    over all its neighbours (walls included, with their volumes); on the cubic
    lattice that is full_form_factor.  Walls get k_default (their pairs use the
    fluid particle's factor)."""
    for i in range(n_query):
        k_out[i] = k_default
        if kind[i] != 0:
            continue
        m2 = 0.0
        m4 = 0.0
        for k in range(offsets[i], offsets[i + 1]):
            fk = f[k]
            if fk == 0.0:
                continue
            j = nbr[k]
            r2 = 0.0
            r4 = 0.0
            for d in range(dim):
                xd = x[i, d] - x[j, d]
                r2 += xd * xd
                r4 += xd * xd * xd * xd
            if r2 == 0.0:
                continue
            m2 -= vol[j] * fk * r2
            m4 -= vol[j] * fk * (r2 - r4 / r2)
        if m4 > 0.0 and m2 > 0.0:
            k_out[i] = (m2 / dim) / (m4 / (dim * (dim - 1.0)))


@njit(cache=True, fastmath=False)
def accelerate(n_query, offsets, nbr, f, x, v, vv, kind, phase, slip, m, rho, p, vol,
               mu, g, alpha, h, c, dim, full_stress, kv, a_out):
    """a_out[i] for fluid particles i < n_query; walls get 0. Returns max |a|^2.
    full_stress: the viscous form `full` with the per-particle factors kv
    (module docstring, full_form_factors; any array when off), else Morris's."""
    amax2 = 0.0
    for i in range(n_query):
        for d in range(dim):
            a_out[i, d] = 0.0
        if kind[i] != 0:
            continue
        vi2 = vol[i] * vol[i]
        mui = mu[phase[i]]
        a0 = 0.0
        a1 = 0.0
        a2 = 0.0
        for k in range(offsets[i], offsets[i + 1]):
            fk = f[k]
            if fk == 0.0:
                continue
            j = nbr[k]
            vj2 = vol[j] * vol[j]
            pij = (rho[j] * p[i] + rho[i] * p[j]) / (rho[i] + rho[j])
            if kind[j] == 0:
                muj = mu[phase[j]]
                eta = 2.0 * mui * muj / (mui + muj) if mui + muj > 0.0 else 0.0
            else:
                eta = mui if slip[j] == 0 else 0.0
            s = (vi2 + vj2) * fk
            xij0 = x[i, 0] - x[j, 0]
            vij0 = vv[i, 0] - vv[j, 0]
            xij1 = x[i, 1] - x[j, 1] if dim > 1 else 0.0
            vij1 = vv[i, 1] - vv[j, 1] if dim > 1 else 0.0
            xij2 = x[i, 2] - x[j, 2] if dim > 2 else 0.0
            vij2 = vv[i, 2] - vv[j, 2] if dim > 2 else 0.0
            if full_stress and eta != 0.0:
                # k (x.v) x / r^2 in place of v (k ~ d + 2): the viscous force along x_ij
                r2 = xij0 * xij0 + xij1 * xij1 + xij2 * xij2
                kij = 0.5 * (kv[i] + kv[j]) if kind[j] == 0 else kv[i]
                q = kij * (xij0 * vij0 + xij1 * vij1 + xij2 * vij2) / r2
                vij0 = q * xij0
                vij1 = q * xij1
                vij2 = q * xij2
            a0 += s * (-pij * xij0 + eta * vij0)
            if dim > 1:
                a1 += s * (-pij * xij1 + eta * vij1)
            if dim > 2:
                a2 += s * (-pij * xij2 + eta * vij2)
            if alpha > 0.0:
                # Monaghan (1992) artificial viscosity on the true velocities.
                dot = 0.0
                r2 = 0.0
                for d in range(dim):
                    xd = x[i, d] - x[j, d]
                    dot += (v[i, d] - v[j, d]) * xd
                    r2 += xd * xd
                if dot < 0.0:
                    muij = h * dot / (r2 + 0.01 * h * h)
                    cij = 0.5 * (c[phase[i]] + c[phase[j]])
                    rhoij = 0.5 * (rho[i] + rho[j])
                    mj = rho[j] * vol[j]
                    pi_ij = -alpha * cij * muij / rhoij
                    fac = -mj * pi_ij * fk
                    a0 += fac * (x[i, 0] - x[j, 0]) * m[i]
                    if dim > 1:
                        a1 += fac * (x[i, 1] - x[j, 1]) * m[i]
                    if dim > 2:
                        a2 += fac * (x[i, 2] - x[j, 2]) * m[i]
        inv_m = 1.0 / m[i]
        a_out[i, 0] = a0 * inv_m + g[0]
        if dim > 1:
            a_out[i, 1] = a1 * inv_m + g[1]
        if dim > 2:
            a_out[i, 2] = a2 * inv_m + g[2]
        an = 0.0
        for d in range(dim):
            an += a_out[i, d] * a_out[i, d]
        if an > amax2:
            amax2 = an
    return amax2
