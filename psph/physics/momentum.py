"""Momentum equation: pressure gradient, viscous stress, artificial viscosity.

Inter-particle-averaged multi-phase form (Hu & Adams 2006; Adami, Hu & Adams
2012/2013), which reduces to the paper's Eq. 5 for one phase and equal masses
and stays stable at density ratio 1000:

    m_i dv_i/dt = sum_j (V_i^2 + V_j^2) [ -p~_ij grad W_ij + eta~_ij (v_i - v_j) W'_ij / r_ij ]

    p~_ij = (rho_j p_i + rho_i p_j) / (rho_i + rho_j)     (density-weighted pressure)
    eta~_ij = 2 eta_i eta_j / (eta_i + eta_j)             (harmonic viscosity)

The viscous part is Morris, Fox & Zhu (1997): with equal volumes it is
sum_j m_j (mu_i + mu_j) x_ij . grad W / (rho_i rho_j r^2) v_ij.  Wall
neighbours enter with their extrapolated pressure and velocity (psph.physics
.walls); free-slip walls exert no shear.  The optional Monaghan artificial
viscosity (paper Eq. 7) is  -sum_j m_j Pi_ij grad W_ij  with
Pi_ij = -alpha h c_ij mu_ij / rho_ij,  mu_ij = v_ij . x_ij / (r^2 + 0.01 h^2)
for approaching pairs.  Body force g is added per unit mass.
"""
import numpy as np
from numba import njit


@njit(cache=True, fastmath=False)
def accelerate(n_query, offsets, nbr, f, x, v, vv, kind, phase, slip, m, rho, p, vol,
               mu, g, alpha, h, c, dim, a_out):
    """a_out[i] for fluid particles i < n_query; walls get 0. Returns max |a|^2."""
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
            a0 += s * (-pij * xij0 + eta * vij0)
            if dim > 1:
                xij1 = x[i, 1] - x[j, 1]
                vij1 = vv[i, 1] - vv[j, 1]
                a1 += s * (-pij * xij1 + eta * vij1)
            if dim > 2:
                xij2 = x[i, 2] - x[j, 2]
                vij2 = vv[i, 2] - vv[j, 2]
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
