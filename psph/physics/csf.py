r"""Sharp-interface surface tension ("basic SPH", paper Eq. 12-13; Morris 2000).

Two phases; the colour C is 1 on the particles of the phase named by
``interface.liquid`` and 0 on the other phase (the colour is the phase: a
sharp interface, no transport equation).  Only built when
``interface.model: csf``; with ``none`` nothing here is imported into a step,
no field is allocated and no halo field is sent.

Pass 1, the colour gradient (interface normal, per unit length), after Adami,
Hu & Adams, J. Comput. Phys. 229 (2010) 5011, Eqs. 14-15, in difference form:

    n_i = 1/V_i sum_j (V_i^2 + V_j^2) (c~_ij - c_i) grad_i W_ij            (1)
    c~_ij = (rho_j c_i + rho_i c_j) / (rho_i + rho_j)
    =>  c~_ij - c_i = rho_i (c_j - c_i) / (rho_i + rho_j)

Subtracting c_i (whose sum sum_j (V_i^2 + V_j^2) grad W_ij vanishes only on a
perfect lattice) makes n exactly 0 wherever all neighbours share the colour,
so a disordered bulk carries no spurious normal.  Wall neighbours are left
out of (1) (equivalently: a wall takes the colour of the particle that looks
at it), so a wall adds no colour gradient.

The halo refresh of n ("cn") follows pass 1: pass 2 reads n_j on ghosts.

Smoothed colour (``interface.colour_smoothing`` = k >= 1, the default 1): (1) takes
the colour after k Shepard averages over the fluid neighbours,

    c^_i = (V_i c_i W(0) + sum_j V_j c_j W_ij) / (V_i W(0) + sum_j V_j W_ij)      (1s)

(smooth_colour; a halo refresh of "cc" after each).  On particles the sharp colour
is a staircase one particle thick: the stress (2) then sits on the two rows next to
the interface, whose particles it drives individually; their radial jitter is the
static drop's spurious current (docs/validation.md, session 17).  The smoothed colour
spreads the same tension (the integral of |grad c| across a monotone profile stays 1)
over about twice the rows: the 2D static drop at 40 per diameter goes from spurious
Ca 1.9e-3 to 4.3e-4 and its Laplace error from 1.8 % to 0.3 % (session 19).  The
colour itself, and everything else that uses it, stays the phase.

Pass 2, one of two forms (``interface.form``):

``stress`` (default): the divergence of the capillary stress (Lafaurie et al.
1994; the SPH form of Hu & Adams, J. Comput. Phys. 213 (2006) 844):

    Pi_i = sigma / |n_i| (|n_i|^2 / d I - n_i n_i)                        (2)
    m_i dv_i/dt += sum_j (V_i^2 Pi_i + V_j^2 Pi_j) . grad_i W_ij            (3)

V_j^2 Pi_j is formed once per particle, real and ghost (volume_stress, from
the refreshed n), then (3) is one pair loop.

Smoothed normal direction (``interface.normal_smoothing``, stress form): on
particles the colour is a staircase, and the direction of (1) scatters about
the interface normal by 7-9 degrees rms on a lattice (whatever the
resolution: it is the staircase seen through one kernel support).  The
anisotropic part n n of (2) then carries only <cos 2 eps> ~ 0.96-0.97 of
the tension, which makes the Laplace jump and the restoring force of a
deformed drop 3-4 % weak.  With the option, (2) takes its direction from the
kernel average of the gradients of the layer,

    s_i = V_i n_i W(0) + sum_j V_j n_j W_ij    (j with n_j != 0)
    Pi_i = sigma |n_i| (I / d - s^_i s^_i),    s^ = s / |s|               (2')

(magnitude from (1), direction from s; smooth_normals), which halves the
scatter and restores the factor to within 0.5 % (docs/validation.md).  It
needs one more pair pass over the layer and one more halo refresh (of the
field "cs"); (3) stays antisymmetric in i, j.
(3) is antisymmetric in i, j: total momentum is conserved to round-off.  The
traceless (I/d) form differs from sigma (|n| I - n n / |n|) by an isotropic
part, which only shifts the pressure inside the interface layer: down by about
sigma |n| (d - 1) / d (half of it in 2D, two thirds in 3D), so scenes need a background pressure that keeps p > 0 there
(docs/model.md).

``curvature``: the CSF body force of Brackbill et al. (1992) / Morris (2000),
which paper Eq. 12-13 cite, with the curvature by the reproducing divergence
of Adami et al. 2010:

    n^_i = n_i / |n_i|  if |n_i| > eps / h (eps = 0.01, Morris 2000), else 0
    kappa_i = d sum_j phi_ij V_j (n^_i - n^_j) . grad_i W_ij
                / sum_j phi_ij V_j |x_ij| |grad_i W_ij|                   (4)
    dv_i/dt += sigma kappa_i n_i / rho_i                                 (5)

phi_ij = 1 when both normals are reliable.  (4) is exact for any field whose gradient is
isotropic when the neighbours fill the kernel's support; but the unit normal's gradient
is not (grad n^ = (I - n^ n^) / R on a sphere: tangential only), and phi restricts the
neighbours to the layer of reliable normals, a few rows thick, whose separations lie
mostly along the interface.  The ratio in (4) then weighs the tangential part of |x_ij|^2
by more than its isotropic share (d - 1) / d, and kappa comes out high: by 2.8 % with the
smoothed colour and 7 % with the sharp colour at 40 per diameter in 2D, which is the
static drop's +2.7 % Laplace error and the oscillating drop's 3-4 % stiff restoring of
sessions 44-45.  The default (``interface.curvature_divergence: tangential``) divides by
the separations' tangential part instead:

    kappa_i = (d - 1) sum_j phi_ij V_j (n^_i - n^_j) . grad_i W_ij
                / sum_j phi_ij V_j |x_ij^t|^2 |grad_i W_ij| / |x_ij|,
    x_ij^t = x_ij - (n^_i . x_ij) n^_i                                   (4t)

Across concentric layers n^ does not change along the normal, so (n^_i - n^_j) . x_ij =
x_ij^t . K . x_ij^t (K the curvature tensor) for every neighbour, and (4t) gives the mean of
the principal curvatures times (d - 1), kappa, however thin the layer (for K isotropic in
the tangent plane: a sphere or circle; otherwise the tangential separations' anisotropy
weighs them, as (4) does).  Where the neighbours lie mostly along the normal instead (a
tip, a neck: the tangential sum would be small and kappa spike), the denominator is held at
no less than the isotropic share (d - 1)/d of the full sum, where (4t) equals (4).  On the
40-per-diameter lattice it gives kappa R = 0.9997
(smoothed colour) and 0.996 (sharp) against (4)'s 1.028 and 1.070 (docs/validation.md,
session 46).  ``adami`` keeps (4).

Two widths (``interface.curvature_widths: [h1, h2]``, in dx; default off).  Each kernel pass
over the interface, the colour gradient (1) and the normal's divergence (4t), smooths a
deformation of degree l like a Gaussian of the kernel's second moment sigma_W^2 (quintic,
3D: 0.2074 h^2), its amplitude by 1 - l (l + 1) sigma_W^2 / (2 R^2): the n = 2 restoring of
(5) is short by 1.24 (h/R)^2 in 3D (docs/validation.md, session 47; 10 % at 12 per diameter
and 1.8 dx).  The option computes (1), (4t) and (5) at both smoothing lengths with the
scene's kernel and combines them as one Richardson step in h^2,

    dv_i/dt += sigma (a kappa1_i n1_i - b kappa2_i n2_i) / rho_i,
    a = h2^2 / (h2^2 - h1^2),  b = a - 1                                  (5w)

(a h1^2 - b h2^2 = 0: the passes' (h/R)^2 terms cancel, a - b = 1 keeps the force's
magnitude).  Both terms run on a second list at h2's support, which keeps only the rows
of particles that see the other colour (interface_rows; the halo reaches h2's support);
the rest of the step keeps the scene's h and list.  (5z) acts on the sum, weighted by the
first width's |n1|.  The capillary time-step limit takes min(h, h1) and a sigma.  In 3D, h =
1.5 / 2.2 dx, the n = 2 stiffness on the lattice is within 5 % of the sharp interface's at
every N from 10 to 24 (one width at 1.8 dx: 0.84-0.96); but the Laplace jump's integral,
whose (h/R)^2 term the one width has with the opposite sign, comes out 2-3 % low (a lattice
residual the one width's term had offset).  In 2D it gains nothing (the lattice residual
dominates there).  A narrow width (1.5 dx) loses much of its restoring on the arrangement a
shear flow leaves at the interface, and the extrapolation multiplies that loss (a = 1.87):
the shear drop then deforms more than with one width; a wide pair (2.2 / 2.8 dx) holds there
(docs/validation.md, session 48).

kappa = -div n^ is positive for a
convex drop of colour 1 (n points into it), so (5) pushes the interface
inwards and raises the drop's pressure by sigma kappa.  (5) is a body force:
it does not conserve momentum.  On a closed interface the sharp force has no
net part (the integral of sigma kappa n over a closed surface is zero), but the
discrete kappa_i of (4) carries errors that do not cancel unless the drop sits
on a symmetry centre of the lattice: a drop placed off it propels itself
(docs/validation.md, session 44 §3: 0.30 M v_rms by t = 0.1 in a periodic cube).

Zero net force (``interface.zero_net_force``, default on with this form): the
net capillary force F = sum_i m_i a_i of (5) over all fluid particles of all
ranks (one Allreduce of four numbers in the solver) is taken back from the
particles with a reliable normal in proportion to their share of the
interface's area, V_i |n_i| (|n| is the surface delta function):

    dv_i/dt -= F V_i |n_i| / (m_i sum_k V_k |n_k|)                       (5z)

so the total momentum is conserved to round-off.  It enforces the continuum's
integral on the sum of all interfaces, not per drop: a contact line, where the
wall takes a net force, is outside it (the option's default is off where
``interface.contact_angle`` is set), and with
several drops a share of one drop's error moves to the others.

Contact angle (``interface.contact_angle`` set; null: none, the walls neutral as above).
The walls are left out of (1), so near a wall the normal is whatever the fluid's colour
alone gives, and the wall holds no angle.  With an angle theta (through the phase of colour
1) the normal of every fluid particle that has a wall neighbour and a reliable normal is
turned to the angle the interface must make with the wall (Brackbill, Kothe & Zemach 1992,
their wall condition; in SPH Breinlinger et al., J. Comput. Phys. 243 (2013) 14):

    g_i = sum_{j wall} V_j grad_i W_ij,   n^w_i = -g_i / |g_i|   (the wall's normal, into the fluid)
    m_i = M_i^-1 n_i,   M_i = sum_{j fluid} V_j (x_j - x_i) (x) (-grad_i W_ij)
    t^_i = (m^_i - (m^_i . n^w_i) n^w_i) / | ... |
    n_i <- |m_i| (sin theta t^_i - cos theta n^w_i)                        (1w)

M_i is the identity on a full support; next to the wall the support is cut, and (1)
without its wall neighbours is short (24 % on the first row of Wendland C2 at 1.3 dx); M^-1
makes it exact for a linear colour (Bonet & Lok 1999's gradient correction), which for the
sharp step overshoots instead (+12 % on the first row).  Without it the stress form's
tension, sigma |n|, fell towards the wall, whose pull along the interface held a 2D cap near
90 degrees (a set 30 read 84 at 20 dx, 59 with it; docs/validation.md, session 49).
theta = 90: the interface meets the wall at a right angle; theta < 90: colour 1 wets the
wall.  n^w is the wall particles' own colour gradient, so it turns round an edge (an
orifice's rim) without a geometry.  A particle
whose normal lies along the wall's (an interface parallel to it: |t| < 1e-6) is left as it
is.  (1w) acts on the normal both forms take, so on the stress form's direction and the
curvature form's divergence alike; with ``normal_smoothing`` the smoothing then averages
it with the layer's uncorrected normals.  The stress form's sum (3) then takes its wall
neighbours with the fluid particle's own stress,

    m_i dv_i/dt += sum_{j fluid} (V_i^2 Pi_i + V_j^2 Pi_j) . grad_i W_ij
                 + sum_{j wall} 2 V_i^2 Pi_i . grad_i W_ij                      (3m)

(a uniform stress then gives no force next to a wall).  Left out, as without an angle, the
walls close the sum as if they held -Pi_i: the stress jumps at the wall, and the force of
that jump on the contact line moved a 2D gas cap at 100:1 the wrong way (set at 60 degrees
through the water, it spread to 160-170 by 40-50 ms; with (3m) near 70; session 49).
The two-width curvature's list keeps no wall neighbours, so the schema refuses it with an
angle.

All loops are @njit(cache=True, fastmath=False), free of MPI and I/O.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

FORMS = ("stress", "curvature")
NORMAL_EPS = 0.01  # Morris (2000): a normal is reliable when |n| > NORMAL_EPS / h


@njit(cache=True, fastmath=False)
def colour_gradient(n_query, offsets, nbr, f, x, kind, C, rho, vol, dim, n_out):
    """Eq. (1): n_i for fluid particles i < n_query; walls (and bulk) get 0."""
    for i in range(n_query):
        for d in range(dim):
            n_out[i, d] = 0.0
        if kind[i] != 0:
            continue
        vi = vol[i]
        vi2 = vi * vi
        ci = C[i]
        a0 = 0.0
        a1 = 0.0
        a2 = 0.0
        for k in range(offsets[i], offsets[i + 1]):
            j = nbr[k]
            if kind[j] != 0:
                continue
            dc = C[j] - ci
            fk = f[k]
            if dc == 0.0 or fk == 0.0:
                continue
            s = (vi2 + vol[j] * vol[j]) * rho[i] / (rho[i] + rho[j]) * dc * fk
            a0 += s * (x[i, 0] - x[j, 0])
            if dim > 1:
                a1 += s * (x[i, 1] - x[j, 1])
            if dim > 2:
                a2 += s * (x[i, 2] - x[j, 2])
        inv = 1.0 / vi
        n_out[i, 0] = a0 * inv
        if dim > 1:
            n_out[i, 1] = a1 * inv
        if dim > 2:
            n_out[i, 2] = a2 * inv


@njit(cache=True, fastmath=False)
def contact_angle_normals(n_query, offsets, nbr, f, x, kind, vol, cn, cos_t, sin_t, eps_n, dim):
    """Eq. (1w): the normal of fluid particles i < n_query next to a wall turned to the contact
    angle (cos_t, sin_t of theta, measured through colour 1), after the wall's truncation of
    the kernel support is undone on it (M_i^-1 n_i).  Returns the count."""
    count = 0
    for i in range(n_query):
        if kind[i] != 0:
            continue
        nn = 0.0
        for d in range(dim):
            nn += cn[i, d] * cn[i, d]
        if nn <= eps_n * eps_n:
            continue
        g0 = 0.0
        g1 = 0.0
        g2 = 0.0
        # M_i = sum_{j fluid} V_j (x_j - x_i) (x) (-grad_i W_ij): the identity on a full support
        m00 = 0.0
        m01 = 0.0
        m02 = 0.0
        m11 = 0.0
        m12 = 0.0
        m22 = 0.0
        for k in range(offsets[i], offsets[i + 1]):
            j = nbr[k]
            r0 = x[i, 0] - x[j, 0]
            r1 = x[i, 1] - x[j, 1] if dim > 1 else 0.0
            r2 = x[i, 2] - x[j, 2] if dim > 2 else 0.0
            s = vol[j] * f[k]
            if kind[j] == 0:
                m00 -= s * r0 * r0
                m01 -= s * r0 * r1
                m02 -= s * r0 * r2
                m11 -= s * r1 * r1
                m12 -= s * r1 * r2
                m22 -= s * r2 * r2
                continue
            g0 += s * r0
            g1 += s * r1
            g2 += s * r2
        gg = math.sqrt(g0 * g0 + g1 * g1 + g2 * g2)
        if gg == 0.0:
            continue
        if dim < 3:
            m22 = 1.0
        if dim < 2:
            m11 = 1.0
        # M^-1 n by cofactors (M symmetric)
        c00 = m11 * m22 - m12 * m12
        c01 = m02 * m12 - m01 * m22
        c02 = m01 * m12 - m02 * m11
        c11 = m00 * m22 - m02 * m02
        c12 = m01 * m02 - m00 * m12
        c22 = m00 * m11 - m01 * m01
        det = m00 * c00 + m01 * c01 + m02 * c02
        a0 = cn[i, 0]
        a1 = cn[i, 1] if dim > 1 else 0.0
        a2 = cn[i, 2] if dim > 2 else 0.0
        if det > 1e-6:
            b0 = (c00 * a0 + c01 * a1 + c02 * a2) / det
            b1 = (c01 * a0 + c11 * a1 + c12 * a2) / det
            b2 = (c02 * a0 + c12 * a1 + c22 * a2) / det
            a0, a1, a2 = b0, b1 if dim > 1 else 0.0, b2 if dim > 2 else 0.0
        nm = math.sqrt(a0 * a0 + a1 * a1 + a2 * a2)
        w0 = -g0 / gg
        w1 = -g1 / gg
        w2 = -g2 / gg
        n0 = a0 / nm
        n1 = a1 / nm
        n2 = a2 / nm
        c = n0 * w0 + n1 * w1 + n2 * w2
        t0 = n0 - c * w0
        t1 = n1 - c * w1
        t2 = n2 - c * w2
        tt = math.sqrt(t0 * t0 + t1 * t1 + t2 * t2)
        if tt < 1e-6:
            continue
        cn[i, 0] = nm * (sin_t * t0 / tt - cos_t * w0)
        if dim > 1:
            cn[i, 1] = nm * (sin_t * t1 / tt - cos_t * w1)
        if dim > 2:
            cn[i, 2] = nm * (sin_t * t2 / tt - cos_t * w2)
        count += 1
    return count


@njit(cache=True, fastmath=False)
def sees_other_colour(n_query, offsets, nbr, kind, C, out):
    """out[i] = 1 for the fluid i < n_query with a fluid neighbour of the other colour, else 0."""
    for i in range(n_query):
        out[i] = 0.0
        if kind[i] != 0:
            continue
        for k in range(offsets[i], offsets[i + 1]):
            j = nbr[k]
            if kind[j] == 0 and C[j] != C[i]:
                out[i] = 1.0
                break


@njit(cache=True, fastmath=False)
def dilate(n_query, offsets, nbr, kind, mark, out):
    """out[i] = 1 for the fluid i < n_query that are marked or have a marked fluid neighbour
    (mark current on ghosts), else 0."""
    for i in range(n_query):
        out[i] = 0.0
        if kind[i] != 0:
            continue
        if mark[i] != 0.0:
            out[i] = 1.0
            continue
        for k in range(offsets[i], offsets[i + 1]):
            j = nbr[k]
            if kind[j] == 0 and mark[j] != 0.0:
                out[i] = 1.0
                break


@njit(cache=True, fastmath=False)
def interface_rows(n_query, offsets, nbr, kind, keep):
    """The two-width curvature's list (5w): from a list built at the wide width's support plus
    the skin, the fluid neighbours of the i < n_query with keep[i] != 0; every other row is
    left empty.  With keep from sees_other_colour the passes of (1), (4t) and (5) give exactly
    0 on an empty row (no colour difference within the support for as long as the list is
    valid: the skin covers the particles' motion), so they cost only the interface's rows;
    each Shepard pass (1s) reaches one support further, one dilate per pass (Solver.prepare).
    Returns (offsets, nbr)."""
    count = np.zeros(n_query + 1, dtype=np.int64)
    for i in range(n_query):
        if keep[i] == 0.0:
            continue
        for k in range(offsets[i], offsets[i + 1]):
            if kind[nbr[k]] == 0:
                count[i + 1] += 1
    for i in range(n_query):
        count[i + 1] += count[i]
    out = np.empty(count[n_query], dtype=nbr.dtype)
    for i in range(n_query):
        if keep[i] == 0.0:
            continue
        p = count[i]
        for k in range(offsets[i], offsets[i + 1]):
            j = nbr[k]
            if kind[j] == 0:
                out[p] = j
                p += 1
    return count, out


@njit(cache=True, fastmath=False)
def smooth_colour(n_query, offsets, nbr, w, kind, vol, C, w0, out):
    """Eq. (1s): the Shepard average of the colour over the fluid neighbours (self
    included) for fluid i < n_query; walls keep their colour. C current on ghosts."""
    for i in range(n_query):
        if kind[i] != 0:
            out[i] = C[i]
            continue
        sw = vol[i] * w0
        sc = sw * C[i]
        for k in range(offsets[i], offsets[i + 1]):
            j = nbr[k]
            if kind[j] != 0 or w[k] == 0.0:
                continue
            vw = vol[j] * w[k]
            sw += vw
            sc += vw * C[j]
        out[i] = sc / sw


@njit(cache=True, fastmath=False)
def smooth_normals(n_query, offsets, nbr, w, kind, vol, cn, w0, dim, s_out):
    """Eq. (2'): s_out[i] = |n_i| s_i / |s_i| for fluid i < n_query with n_i != 0 (else 0);
    cn current on ghosts, w the pairs' kernel values, w0 = W(0)."""
    for i in range(n_query):
        for d in range(dim):
            s_out[i, d] = 0.0
        if kind[i] != 0:
            continue
        ni = 0.0
        for d in range(dim):
            ni += cn[i, d] * cn[i, d]
        if ni == 0.0:
            continue
        s0 = vol[i] * w0 * cn[i, 0]
        s1 = vol[i] * w0 * cn[i, 1] if dim > 1 else 0.0
        s2 = vol[i] * w0 * cn[i, 2] if dim > 2 else 0.0
        for k in range(offsets[i], offsets[i + 1]):
            j = nbr[k]
            if kind[j] != 0 or w[k] == 0.0:
                continue
            vw = vol[j] * w[k]
            s0 += vw * cn[j, 0]
            if dim > 1:
                s1 += vw * cn[j, 1]
            if dim > 2:
                s2 += vw * cn[j, 2]
        ss = s0 * s0 + s1 * s1 + s2 * s2
        if ss == 0.0:
            continue
        g = math.sqrt(ni / ss)
        s_out[i, 0] = g * s0
        if dim > 1:
            s_out[i, 1] = g * s1
        if dim > 2:
            s_out[i, 2] = g * s2


@njit(cache=True, fastmath=False)
def volume_stress(n_all, kind, vol, cn, sigma, dim, q_out, per_length=True, walls=False):
    """V_i^2 Pi_i for every particle i < n_all (real and ghost); 0 where n = 0, and for walls
    unless walls (the diffuse interface: walls carry the gradient of their wetting colour).
    per_length (CSF, Eq. 2): Pi = sigma / |n| (|n|^2 / d I - n n); otherwise
    (diffuse interface, psph.physics.diffuse Eq. 4, n = grad C, sigma = kappa):
    Pi = sigma (|n|^2 / d I - n n)."""
    for i in range(n_all):
        for a in range(3):
            for b in range(3):
                q_out[i, a, b] = 0.0
        if kind[i] != 0 and not walls:
            continue
        nn = 0.0
        for d in range(dim):
            nn += cn[i, d] * cn[i, d]
        if nn == 0.0:
            continue
        s = vol[i] * vol[i] * (sigma / math.sqrt(nn) if per_length else sigma)
        iso = nn / dim
        for a in range(dim):
            for b in range(dim):
                q_out[i, a, b] = -s * cn[i, a] * cn[i, b]
            q_out[i, a, a] += s * iso


@njit(cache=True, fastmath=False)
def stress_force(n_query, offsets, nbr, f, x, kind, m, q, dim, a_out, wall_mirror=False):
    """Eq. (3): adds the capillary acceleration to a_out[i] (fluid i < n_query);
    q = V^2 Pi from volume_stress, current on ghosts.  Wall neighbours are left out
    (which closes the sum as if a wall held -q_i), or with wall_mirror (the contact
    angle, (1w)) enter with the fluid particle's own stress, q_j := q_i (3m)."""
    for i in range(n_query):
        if kind[i] != 0:
            continue
        acc0 = 0.0
        acc1 = 0.0
        acc2 = 0.0
        for k in range(offsets[i], offsets[i + 1]):
            j = nbr[k]
            fk = f[k]
            if fk == 0.0:
                continue
            jj = j
            if kind[j] != 0:
                if not wall_mirror:
                    continue
                jj = i
            g0 = fk * (x[i, 0] - x[j, 0])
            g1 = fk * (x[i, 1] - x[j, 1]) if dim > 1 else 0.0
            g2 = fk * (x[i, 2] - x[j, 2]) if dim > 2 else 0.0
            acc0 += (q[i, 0, 0] + q[jj, 0, 0]) * g0 + (q[i, 0, 1] + q[jj, 0, 1]) * g1 + (q[i, 0, 2] + q[jj, 0, 2]) * g2
            acc1 += (q[i, 1, 0] + q[jj, 1, 0]) * g0 + (q[i, 1, 1] + q[jj, 1, 1]) * g1 + (q[i, 1, 2] + q[jj, 1, 2]) * g2
            acc2 += (q[i, 2, 0] + q[jj, 2, 0]) * g0 + (q[i, 2, 1] + q[jj, 2, 1]) * g1 + (q[i, 2, 2] + q[jj, 2, 2]) * g2
        inv_m = 1.0 / m[i]
        a_out[i, 0] += acc0 * inv_m
        if dim > 1:
            a_out[i, 1] += acc1 * inv_m
        if dim > 2:
            a_out[i, 2] += acc2 * inv_m


@njit(cache=True, fastmath=False)
def curvature_force(n_query, offsets, nbr, f, x, kind, rho, vol, cn, sigma, eps_n, dim, a_out, kappa_out,
                    tangential):
    """Eqs. (4t) or (4), then (5): adds sigma kappa n / rho to a_out[i]; kappa_out[i] (0 if
    unreliable).  tangential: (4t), the separations projected on i's tangent plane; else (4)."""
    eps2 = eps_n * eps_n
    for i in range(n_query):
        kappa_out[i] = 0.0
        if kind[i] != 0:
            continue
        ni2 = 0.0
        for d in range(dim):
            ni2 += cn[i, d] * cn[i, d]
        if ni2 <= eps2:
            continue
        inv_i = 1.0 / math.sqrt(ni2)
        num = 0.0
        den = 0.0
        den_full = 0.0
        for k in range(offsets[i], offsets[i + 1]):
            j = nbr[k]
            if kind[j] != 0:
                continue
            fk = f[k]
            if fk == 0.0:
                continue
            nj2 = 0.0
            for d in range(dim):
                nj2 += cn[j, d] * cn[j, d]
            if nj2 <= eps2:
                continue
            inv_j = 1.0 / math.sqrt(nj2)
            dot = 0.0
            r2 = 0.0
            rn = 0.0
            for d in range(dim):
                xd = x[i, d] - x[j, d]
                dot += (cn[i, d] * inv_i - cn[j, d] * inv_j) * xd
                r2 += xd * xd
                rn += cn[i, d] * inv_i * xd
            num += vol[j] * dot * fk
            den_full += vol[j] * r2 * (-fk)  # |x_ij| |grad W_ij| = -F_ij r^2
            den += vol[j] * (r2 - rn * rn) * (-fk)  # |x_ij^t|^2: the separation's part in i's tangent plane
        if den_full <= 0.0:
            continue
        if tangential:
            # (4t), never below the isotropic share (d-1)/d of the full sum: where the
            # neighbours lie along the normal (a tip, a neck) it falls back to (4)
            kap = (dim - 1) * num / max(den, (dim - 1) / dim * den_full)
        else:
            kap = dim * num / den_full
        kappa_out[i] = kap
        fac = sigma * kap / rho[i]
        for d in range(dim):
            a_out[i, d] += fac * cn[i, d]


@njit(cache=True, fastmath=False, inline="always")
def _reliable_norm(cn, i, dim, eps_n):
    """|n_i| where the normal is reliable (|n_i| > eps_n, Morris 2000), else 0."""
    ni2 = 0.0
    for d in range(dim):
        ni2 += cn[i, d] * cn[i, d]
    return math.sqrt(ni2) if ni2 > eps_n * eps_n else 0.0


@njit(cache=True, fastmath=False)
def curvature_net_force(n_query, kind, m, vol, cn, a_cap, eps_n, dim, out):
    """The local part of (5z): out[:dim] = sum_i m_i a_cap[i] (the capillary acceleration
    alone) over fluid i < n_query, out[3] = sum_i V_i |n_i| over those with a reliable normal."""
    for d in range(4):
        out[d] = 0.0
    for i in range(n_query):
        if kind[i] != 0:
            continue
        for d in range(dim):
            out[d] += m[i] * a_cap[i, d]
        out[3] += vol[i] * _reliable_norm(cn, i, dim, eps_n)


@njit(cache=True, fastmath=False)
def remove_net_force(n_query, kind, m, vol, cn, net, eps_n, dim, a_out):
    """(5z): adds -net[:dim] V_i |n_i| / (m_i net[3]) to a_out[i] for fluid i < n_query with a
    reliable normal; net is the global sum of curvature_net_force's out (net[3] > 0)."""
    inv_w = 1.0 / net[3]
    for i in range(n_query):
        if kind[i] != 0:
            continue
        ni = _reliable_norm(cn, i, dim, eps_n)
        if ni == 0.0:
            continue
        s = vol[i] * ni * inv_w / m[i]
        for d in range(dim):
            a_out[i, d] -= s * net[d]


@njit(cache=True, fastmath=False)
def artificial_stress(n_all, kind, vol, p, cn, sigma, dim, eps_as, per_length, r_out):
    """V_i^2 R_i (a scalar: R_i = r_i I) of the artificial stress (Monaghan 2000; Gray, Monaghan & Swift 2001) for
    every fluid particle i < n_all (real and ghost), isotropic: R_i = -eps_as s_i I with s_i
    the largest principal value of the total stress S = -p I + Pi when it is tensile (> 0),
    else R_i = 0.  Pi is volume_stress's (principal axes: n and the plane normal to it), so
    s_i = -p_i + sigma' |n_i|^2 / d, the interface's tangential tension above the pressure
    (sigma' = sigma / |n| per_length, else sigma); where n = 0, s_i = -p_i.
    Isotropic on purpose: Monaghan's tensor form (R along the tensile axes only) is a
    tangential compression in the interface band, i.e. it cancels part of the surface
    tension (static drop, N = 20, p_b = 0: Laplace jump 7 % low at eps 0.3, 22 % at 1.0);
    an isotropic R has no net normal force across a band (docs/model.md)."""
    for i in range(n_all):
        r_out[i] = 0.0
        if kind[i] != 0:
            continue
        nn = 0.0
        for d in range(dim):
            nn += cn[i, d] * cn[i, d]
        st = -p[i]
        if nn > 0.0:
            st += (sigma / math.sqrt(nn) if per_length else sigma) * nn / dim
        if st <= 0.0:
            continue
        r_out[i] = -eps_as * st * vol[i] * vol[i]


@njit(cache=True, fastmath=False)
def artificial_stress_force(n_query, offsets, nbr, w, f, x, kind, m, r, inv_wdx, dim, a_out):
    """Adds sum_j f_ij^4 (V_i^2 R_i + V_j^2 R_j) . grad_i W_ij / m_i to a_out[i] (fluid i <
    n_query), f_ij = W_ij / W(dx): the repulsion grows as a pair comes closer than the
    lattice spacing and fades beyond it.  R is isotropic (artificial_stress); antisymmetric
    in i, j, so momentum is conserved."""
    for i in range(n_query):
        if kind[i] != 0:
            continue
        acc0 = 0.0
        acc1 = 0.0
        acc2 = 0.0
        ri = r[i]
        for k in range(offsets[i], offsets[i + 1]):
            j = nbr[k]
            fk = f[k]
            if fk == 0.0 or kind[j] != 0:
                continue
            rs = ri + r[j]
            if rs == 0.0:
                continue
            fw = w[k] * inv_wdx
            fw = fw * fw
            s = rs * fw * fw * fk
            acc0 += s * (x[i, 0] - x[j, 0])
            if dim > 1:
                acc1 += s * (x[i, 1] - x[j, 1])
            if dim > 2:
                acc2 += s * (x[i, 2] - x[j, 2])
        inv_m = 1.0 / m[i]
        a_out[i, 0] += acc0 * inv_m
        if dim > 1:
            a_out[i, 1] += acc1 * inv_m
        if dim > 2:
            a_out[i, 2] += acc2 * inv_m
