r"""Transport-velocity formulation (Adami, Hu & Adams, J. Comput. Phys. 241
(2013) 292): the background pressure moves the particles, not the momentum.

With ``eos.transport_velocity`` the EOS pressure is the gauge pressure alone
(psph.model sets p_background = 0 for the momentum equation), and the
particles are advected with

    v~_i = v_i + dt/2 a_b,i,    a_b,i = -(p_b / m_i) sum_j (V_i^2 + V_j^2) grad_i W_ij    (Adami Eq. 13)

A constant p_b has no gradient, so in the momentum equation it exerts a force
only through the discretisation error of sum_j (V_i^2 + V_j^2) grad W_ij, which
is zero on a regular arrangement and pushes particles back towards one: a
regularising (anti-clumping) force.  In the momentum equation that force also
acts on the flow: it is an elastic "lattice stiffness" that resists and damps
interface motion (measured: the oscillating drop stops oscillating at
p_b = sigma / h and 40 particles per diameter, docs/validation.md).  Moving it
into the transport velocity keeps the regularisation and leaves the momentum
equation without it.

The momentum equation is then written along the particles' (transport) path;
the difference to the material path is the extra stress A = rho v (x) (v~ - v)
(Adami et al. Eq. 12, `offset_stress_force`).  v~ - v = dt/2 a_b is O(dt) but
not negligible: with p_b = rho c^2 and dt = h / (4 c), |v~ - v| ~ c/8 times the
particle disorder, a few per cent of the flow speed (measured: without it the
Taylor-Green decay rate at N = 50 is 53 % off).  The integrator adds it once dt
is known (psph/integrate.py).  The continuity equation is not used with this
formulation (psph.schema requires summation density, which follows the
particles wherever they move).

Wall neighbours enter with their extrapolated volume (a fluid particle is
neither drawn to nor pushed off a wall more than by fluid at the same spacing).
"""
from numba import njit


@njit(cache=True, fastmath=False)
def background_acceleration(n_query, offsets, nbr, f, x, kind, m, vol, pb, dim, out):
    """out[i] = a_b,i for fluid particles i < n_query (walls: 0); f = W'(r)/r per pair."""
    for i in range(n_query):
        for d in range(dim):
            out[i, d] = 0.0
        if kind[i] != 0:
            continue
        vi2 = vol[i] * vol[i]
        a0 = 0.0
        a1 = 0.0
        a2 = 0.0
        for k in range(offsets[i], offsets[i + 1]):
            fk = f[k]
            if fk == 0.0:
                continue
            j = nbr[k]
            s = (vi2 + vol[j] * vol[j]) * fk
            a0 += s * (x[i, 0] - x[j, 0])
            if dim > 1:
                a1 += s * (x[i, 1] - x[j, 1])
            if dim > 2:
                a2 += s * (x[i, 2] - x[j, 2])
        c = -pb / m[i]
        out[i, 0] = c * a0
        if dim > 1:
            out[i, 1] = c * a1
        if dim > 2:
            out[i, 2] = c * a2


@njit(cache=True, fastmath=False)
def offset_stress_force(n_query, offsets, nbr, f, x, v, dvt, kind, m, rho, vol, dim, a_out):
    """Adds Adami et al.'s (2013, Eq. 12) extra-stress term to a_out[i], i < n_query:

        (1/m_i) sum_j (V_i^2 + V_j^2) 1/2 (A_i + A_j) . grad_i W_ij,   A = rho v (x) (v~ - v),

    dvt = v~ - v per particle (0 on walls).  It is the divergence of the momentum
    carried by the difference between the advection and the momentum velocity:
    the momentum equation is written along the particles' (transport) path."""
    for i in range(n_query):
        if kind[i] != 0:
            continue
        vi2 = vol[i] * vol[i]
        a0 = 0.0
        a1 = 0.0
        a2 = 0.0
        for k in range(offsets[i], offsets[i + 1]):
            fk = f[k]
            if fk == 0.0:
                continue
            j = nbr[k]
            di = 0.0  # dvt_i . x_ij
            dj = 0.0
            for d in range(dim):
                xd = x[i, d] - x[j, d]
                di += dvt[i, d] * xd
                if kind[j] == 0:
                    dj += dvt[j, d] * xd
            s = 0.5 * (vi2 + vol[j] * vol[j]) * fk
            ci = s * rho[i] * di
            cj = s * rho[j] * dj
            a0 += ci * v[i, 0] + cj * v[j, 0]
            if dim > 1:
                a1 += ci * v[i, 1] + cj * v[j, 1]
            if dim > 2:
                a2 += ci * v[i, 2] + cj * v[j, 2]
        inv_m = 1.0 / m[i]
        a_out[i, 0] += a0 * inv_m
        if dim > 1:
            a_out[i, 1] += a1 * inv_m
        if dim > 2:
            a_out[i, 2] += a2 * inv_m
