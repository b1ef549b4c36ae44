r"""Particle shifting: a regularisation of the particle distribution (optional).

Off unless the scene sets ``shifting.enabled``; nothing here runs otherwise
(the integrator's hook is skipped and no field is added).  Fickian particle shifting of Xu, Stansby & Laurence (2009)
and Lind, Xu, Stansby & Rogers, J. Comput. Phys. 231 (2012) 1499, in the
WCSPH form of the delta+-SPH model of Sun, Colagrossi, Marrone & Zhang,
Comput. Methods Appl. Mech. Eng. 315 (2017) 25.

After every time step each fluid particle i is moved by

    delta r_i = -D grad C_i,        D = A h U dt                          (1)

    grad C_i = sum_j V_j [1 + R (W_ij / W(dx))^n] grad_i W_ij            (2)

with V_j = m_j / rho_j for fluid neighbours and the rest volume m_j / rho0
for wall neighbours (walls are part of the support, so a fluid particle is
neither drawn towards nor pushed into a wall; their extrapolated density,
which carries the wall pressure, would make a wall under hydrostatic pressure
look dilute by p / (gamma B) and draw the fluid towards it),
the anti-clumping factor of Monaghan (2000) with R = 0.2, n = 4 (as in Lind
et al. 2012 and Sun et al. 2017), U a velocity scale (the current maximum
fluid speed unless the scene gives one) and A the dimensionless coefficient.
Sun et al. write (1) as  delta r_i = -CFL Ma (2h)^2 grad C_i  with
CFL = c0 dt / h and Ma = U / c0, i.e. A = 4; Lind et al. write D = A h |u_i| dt
with A in [1, 6] (a local speed, which leaves stagnation points unshifted;
psph uses the global U as Sun et al. do).  Over a time interval the shift is
a diffusion of the particle concentration with diffusivity A h U, O(h), so it
vanishes as the resolution increases.

The magnitude is capped:  |delta r_i| <= max_shift (a length).

Free surfaces: the shift must not move a particle normal to a free surface
(it would push the surface layer outwards).  A particle whose Shepard sum

    s_i = V_i W(0) + sum_j V_j W_ij                                      (3)

is below ``surface_threshold`` (s = 1 inside, ~1/2 on a flat surface) has its
incomplete support towards the outward normal n_i = -g_i / |g_i|,
g_i = sum_j V_j grad_i W_ij, and keeps only the tangential part of the shift
(the tangential-only free-surface shift of Lind et al. 2012, and of Sun et al.
2017 near the surface):

    delta r_i <- (I - n_i n_i) delta r_i.

Two-phase interfaces (``interface_tangential``, on for scenes with an
interface model): a particle with a fluid neighbour of another phase keeps
only the part of its shift tangential to the interface, the normal being
that of the other phases' indicator,

    m_i = sum_{j fluid, phase_j != phase_i} V_j grad_i W_ij,
    delta r_i <- (I - m_i m_i / |m_i|^2) delta r_i,

as at a free surface (the multiphase shifting of Mokos et al., Comput. Part.
Mech. 4 (2017) 115, treats the interface that way): a normal shift would
carry particles of one phase (their mass, density and, for DI-SPH, their C)
across the interface and smear it.  The tangential shift moves a particle
along its level set, so C needs no Taylor correction (grad C is normal to
the interface) and stays carried exactly: sum m C is untouched.

Taylor correction (Xu et al. 2009; Lind et al. 2012): a field phi
carried by the particle is re-interpolated to the shifted position,

    phi_i <- phi_i + delta r_i . grad phi_i,
    grad phi_i = sum_j V_j (phi_j - phi_i) grad_i W_ij,                  (4)

(here V_j = m_j / rho_j for every neighbour, as in the momentum equation)

for the velocity (with the wall particles' extrapolated velocity vv, i.e.
the no-slip mirror velocity, so the gradient next to a wall is right) and,
when the density is carried as state (continuity equation), for rho.  With
summation density rho follows from the new positions and needs no correction.

Everything is evaluated from the corrector state of the step (x*, v*, rho*
with ghosts current, as the corrector's own evaluation left them), so no extra
halo refresh is needed; the shift is applied after the step's update.
Particles are neither created nor removed and masses are untouched.

All loops are @njit(cache=True, fastmath=False), free of MPI and I/O.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..kernels.smoothing import w as kernel_w

# Anti-clumping term of Eq. (2) (Monaghan 2000; Lind et al. 2012).
R_TENSILE = 0.2
N_TENSILE = 4


@njit(cache=True, fastmath=False)
def shift(n_query, offsets, nbr, wv, fv, h, dim, x, vv, rho, vol, m, kind, phase, rho0, w0, w_dx, R, nexp, D,
          max_shift, surface_threshold, interface_tangential, carry_rho, dr_out, dv_out, drho_out):
    """delta r (Eqs. 1-3), (delta r . grad) v and (delta r . grad) rho (Eq. 4).

    For fluid particles i in [0, n_query); walls get zeros.  Neighbours j may
    be real, periodic images, MPI ghosts or walls.  wv, fv: the solver's pair
    kernel values W and W'/r of the corrector state (reused, not recomputed:
    the PySPH comparison's profile, 30.5 -> 16.1 ms per call at Taylor-Green
    N = 100).  Returns the number of particles whose shift was capped.
    """
    ncap = 0
    support = 2.0 * h
    gc = np.zeros(3)  # grad C, Eq. 2
    gn = np.zeros(3)  # plain kernel-gradient sum (surface normal)
    gm = np.zeros(3)  # other phases' indicator gradient (interface normal)
    gv = np.zeros((3, 3))  # gv[a, b] = d v_a / d x_b, Eq. 4
    gr = np.zeros(3)  # grad rho, Eq. 4
    xij = np.zeros(3)
    dr = np.zeros(3)
    for i in range(n_query):
        for d in range(dim):
            dr_out[i, d] = 0.0
            dv_out[i, d] = 0.0
        drho_out[i] = 0.0
        if kind[i] != 0:
            continue
        for a in range(3):
            gc[a] = 0.0
            gn[a] = 0.0
            gm[a] = 0.0
            gr[a] = 0.0
            dr[a] = 0.0
            for b in range(3):
                gv[a, b] = 0.0
        s = vol[i] * w0
        other = False
        for k in range(offsets[i], offsets[i + 1]):
            j = nbr[k]
            r2 = 0.0
            for d in range(dim):
                xij[d] = x[i, d] - x[j, d]
                r2 += xij[d] * xij[d]
            if r2 == 0.0 or r2 >= support * support:
                continue
            wk = wv[k]
            fk = fv[k]  # grad_i W_ij = fk (x_i - x_j)
            # concentration weight: fluid m/rho, walls their rest volume m/rho0
            cj = vol[j] if kind[j] == 0 else m[j] / rho0[phase[j]]
            s += cj * wk
            q = wk / w_dx
            cf = cj * fk
            fac = cf * (1.0 + R * q ** nexp)
            for d in range(dim):
                gc[d] += fac * xij[d]
                gn[d] += cf * xij[d]
            if interface_tangential and kind[j] == 0 and phase[j] != phase[i]:
                other = True
                for d in range(dim):
                    gm[d] += cf * xij[d]
            vf = vol[j] * fk
            for a in range(dim):
                dva = vf * (vv[j, a] - vv[i, a])
                for b in range(dim):
                    gv[a, b] += dva * xij[b]
            if carry_rho:
                drj = vf * (rho[j] - rho[i])
                for d in range(dim):
                    gr[d] += drj * xij[d]
        for d in range(dim):
            dr[d] = -D * gc[d]
        if s < surface_threshold:
            # Near a free surface: keep the tangential part only.
            gnn = 0.0
            for d in range(dim):
                gnn += gn[d] * gn[d]
            if gnn > 0.0:
                inv = 1.0 / math.sqrt(gnn)
                dot = 0.0
                for d in range(dim):
                    dot += dr[d] * gn[d] * inv
                for d in range(dim):
                    dr[d] -= dot * gn[d] * inv
            else:
                for d in range(dim):
                    dr[d] = 0.0
        if other:
            # Next to another phase: keep the part tangential to the interface.
            gmm = 0.0
            for d in range(dim):
                gmm += gm[d] * gm[d]
            if gmm > 0.0:
                dot = 0.0
                for d in range(dim):
                    dot += dr[d] * gm[d]
                for d in range(dim):
                    dr[d] -= dot * gm[d] / gmm
            else:
                for d in range(dim):
                    dr[d] = 0.0
        mag2 = 0.0
        for d in range(dim):
            mag2 += dr[d] * dr[d]
        if mag2 > max_shift * max_shift:
            sc = max_shift / math.sqrt(mag2)
            for d in range(dim):
                dr[d] *= sc
            ncap += 1
        for d in range(dim):
            dr_out[i, d] = dr[d]
        for a in range(dim):
            acc = 0.0
            for b in range(dim):
                acc += gv[a, b] * dr[b]
            dv_out[i, a] = acc
        if carry_rho:
            acc = 0.0
            for d in range(dim):
                acc += gr[d] * dr[d]
            drho_out[i] = acc
    return ncap


class Shift:
    """The shift of one step: computed from the corrector state, applied after the update."""

    __slots__ = ("dr", "dv", "drho", "n_capped", "carry_rho")

    def __init__(self, dr, dv, drho, n_capped, carry_rho):
        self.dr, self.dv, self.drho, self.n_capped, self.carry_rho = dr, dv, drho, n_capped, carry_rho


def compute(model, offsets, nbr, P, dt: float, vmax: float, wv, fv) -> Shift:
    """Shift of the real particles from the current (corrector) state of P.

    `offsets`, `nbr`: the step's neighbour list (psph.solver.Solver); the
    arrays of P (real and ghost) must hold the state the corrector evaluated.
    `vmax`: the global maximum fluid speed (used when the scene gives no U).
    """
    n = P.n_real
    A = P.arrays
    U = model.shift_velocity if model.shift_velocity is not None else vmax
    D = model.shift_coefficient * model.h * U * dt
    w0 = float(kernel_w(model.kid, 0.0, model.h, model.dim))
    w_dx = float(kernel_w(model.kid, model.dx, model.h, model.dim))
    carry = model.density_method == "continuity"
    dr = np.zeros((n, model.dim))
    dv = np.zeros((n, model.dim))
    drho = np.zeros(n)
    ncap = shift(n, offsets, nbr, wv, fv, model.h, model.dim, A["x"], A["vv"], A["rho"], A["vol"], A["m"],
                 A["kind"], A["phase"], model.rho0, w0, w_dx, R_TENSILE, N_TENSILE, D, model.shift_max,
                 model.shift_surface_threshold, model.shift_interface_tangential, carry, dr, dv, drho)
    return Shift(dr, dv, drho, int(ncap), carry)


def apply(P, s: Shift) -> None:
    """Move the real fluid particles and Taylor-correct v (and rho if carried)."""
    fl = P.real("kind") == 0
    P.real("x")[fl] += s.dr[fl]
    P.real("v")[fl] += s.dv[fl]
    if s.carry_rho:
        P.real("rho")[fl] += s.drho[fl]
