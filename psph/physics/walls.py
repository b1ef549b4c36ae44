"""Wall (dummy) particles: pressure and velocity extrapolated from the fluid.

Adami, Hu & Adams, J. Comput. Phys. 231 (2012) 7057, Eqs. 22-28:

    v~_w = sum_f v_f W_wf / sum_f W_wf,      v_w = 2 v_prescribed - v~_w  (no slip)
    p_w  = [sum_f p_f W_wf + (g - a_w) . sum_f rho_f (x_w - x_f) W_wf] / sum_f W_wf
    rho_w = rho0 ((p_w - p_b)/B + 1)^(1/gamma),   V_w = m_w / rho_w

Walls moving at a constant prescribed velocity have a_w = 0.  The optional
Lennard-Jones repulsion of the paper (Eq. 10) is in `lennard_jones`.
"""
from numba import njit

from .eos import density_from_pressure


@njit(cache=True, fastmath=False)
def extrapolate(n_query, offsets, nbr, w, x, v, kind, phase, slip, rho, p, m, vwall, g,
                rho0, B, gamma, pb, dim, vv_out, vol_out):
    """Fill p, rho, vol and the viscous velocity vv of wall particles in [0, n_query)."""
    for i in range(n_query):
        if kind[i] != 1:
            continue
        sw = 0.0
        sp = 0.0
        sg = 0.0
        vt0 = 0.0
        vt1 = 0.0
        vt2 = 0.0
        for k in range(offsets[i], offsets[i + 1]):
            j = nbr[k]
            if kind[j] != 0:
                continue
            wk = w[k]
            if wk == 0.0:
                continue
            sw += wk
            sp += p[j] * wk
            dot = 0.0
            for d in range(dim):
                dot += g[d] * (x[i, d] - x[j, d])
            sg += rho[j] * dot * wk
            vt0 += v[j, 0] * wk
            if dim > 1:
                vt1 += v[j, 1] * wk
            if dim > 2:
                vt2 += v[j, 2] * wk
        r0 = rho0[phase[i]]
        if sw > 0.0:
            pw = (sp + sg) / sw
            vt = (vt0 / sw, vt1 / sw, vt2 / sw)
        else:
            pw = pb
            vt = (vwall[i, 0], vwall[i, 1] if dim > 1 else 0.0, vwall[i, 2] if dim > 2 else 0.0)
        p[i] = pw
        rw = density_from_pressure(pw, r0, B, gamma, pb)
        rho[i] = rw
        vol_out[i] = m[i] / rw
        for d in range(dim):
            if slip[i] == 0:
                vv_out[i, d] = 2.0 * vwall[i, d] - vt[d]
            else:
                vv_out[i, d] = vt[d]


@njit(cache=True, fastmath=False)
def lennard_jones(n_query, offsets, nbr, x, kind, r0, D, dim, a_out):
    """Paper Eq. 10: F = D [(r0/r)^12 - (r0/r)^6] x_ij / r^2 for r < r0, from walls."""
    for i in range(n_query):
        if kind[i] != 0:
            continue
        for k in range(offsets[i], offsets[i + 1]):
            j = nbr[k]
            if kind[j] != 1:
                continue
            r2 = 0.0
            for d in range(dim):
                dd = x[i, d] - x[j, d]
                r2 += dd * dd
            if r2 >= r0 * r0 or r2 == 0.0:
                continue
            q2 = r0 * r0 / r2
            q6 = q2 * q2 * q2
            fac = D * (q6 * q6 - q6) / r2
            for d in range(dim):
                a_out[i, d] += fac * (x[i, d] - x[j, d])
