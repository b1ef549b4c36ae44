"""Density: number-density summation and the continuity equation.

Summation (multi-phase form, Hu & Adams 2006): sigma_i = sum_j W_ij (self
included), V_i = 1/sigma_i, rho_i = m_i sigma_i.  Only the particle's own mass
enters, so the density does not smear across an interface of density ratio
1000.  With equal masses it equals the paper's Eq. 4 numerator over a uniform
lattice; the paper's normalised form (Eq. 4) needs rho_j of the previous step
and smears density across interfaces, so it is not used.

Continuity (multi-phase form): d rho_i / dt = rho_i sum_j V_j (v_i - v_j) . grad W_ij
with V_j = m_j / rho_j; walls contribute with their prescribed velocity.
"""
from numba import njit


@njit(cache=True, fastmath=False)
def number_density(n_query, offsets, nbr, w, w0, kind, m, sigma_out, rho_out, vol_out):
    for i in range(n_query):
        if kind[i] != 0:
            continue
        s = w0
        for k in range(offsets[i], offsets[i + 1]):
            s += w[k]
        sigma_out[i] = s
        rho_out[i] = m[i] * s
        vol_out[i] = 1.0 / s


@njit(cache=True, fastmath=False)
def continuity(n_query, offsets, nbr, f, x, v, vwall, kind, rho, vol, dim, drho_out):
    for i in range(n_query):
        if kind[i] != 0:
            drho_out[i] = 0.0
            continue
        acc = 0.0
        for k in range(offsets[i], offsets[i + 1]):
            j = nbr[k]
            fk = f[k]
            if fk == 0.0:
                continue
            dot = 0.0
            for d in range(dim):
                vj = v[j, d] if kind[j] == 0 else vwall[j, d]
                dot += (v[i, d] - vj) * (x[i, d] - x[j, d])
            acc += vol[j] * dot * fk
        drho_out[i] = rho[i] * acc


@njit(cache=True, fastmath=False)
def diffusion(n_query, offsets, nbr, f, x, kind, phase, rho, vol, rho0, g, B, gamma, delta_h_c, dim, drho_out):
    """delta-SPH density diffusion with the hydrostatic correction of Fourtakas et al.
    (2019, Comput. Fluids 190), added to d rho/dt of the continuity equation:

        D_i = 2 delta h c0 sum_j V_j (rho_j - rho_i - rho^H_ji) x_ji . grad_i W_ij / r_ij^2
            = -2 delta h c0 sum_j V_j (rho_j - rho_i - rho^H_ji) F_ij
        rho^H_ji = rho0 [(1 + rho0 g . (x_j - x_i) / B)^(1/gamma) - 1]

    It damps the high-frequency pressure noise of weakly compressible SPH; the
    hydrostatic part keeps it from driving a flow in a column at rest.  Only
    fluid pairs of the same phase are coupled (no diffusion across walls or
    across an interface).
    """
    inv_g = 1.0 / gamma
    # Without a body force rho^H = 0 exactly: skip its fractional power per pair
    # (profiled by the PySPH comparison: 17.3 -> 3.0 ms per call, Taylor-Green N = 100).
    gravity = False
    for d in range(dim):
        if g[d] != 0.0:
            gravity = True
    for i in range(n_query):
        if kind[i] != 0:
            continue
        r0 = rho0[phase[i]]
        acc = 0.0
        for k in range(offsets[i], offsets[i + 1]):
            j = nbr[k]
            fk = f[k]
            if fk == 0.0 or kind[j] != 0 or phase[j] != phase[i]:
                continue
            rh = 0.0
            if gravity:
                gz = 0.0
                for d in range(dim):
                    gz += g[d] * (x[j, d] - x[i, d])
                arg = 1.0 + r0 * gz / B
                rh = r0 * (arg ** inv_g - 1.0) if arg > 0.0 else -r0
            acc += vol[j] * (rho[j] - rho[i] - rh) * fk
        drho_out[i] += -2.0 * delta_h_c * acc
