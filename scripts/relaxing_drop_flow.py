"""The flow inside and around a relaxing drop (scripts/relaxing_drop2d.yaml,
scripts/relaxing_drop_cube.yaml) against the Stokes flow its deformation drives in the same
periodic box: where the SPH drop moves as it should and where it does not.

For equal viscosities (lam = 1) the problem is one uniform fluid of viscosity mu with a
surface force on the drop, so its periodic solution is an FFT on a grid,
u_k = (I - k k / k^2) f_k / (mu k^2).  The force is the sharp capillary force of the spheroid
(ellipse) with the drop particles' second moments, f = sigma (kappa - mean) grad(chi), its
indicator chi smoothed over --width radii (spheroid_stokes); the flow of a finite deformation
differs from the linear one at first order in D (in 3D the equator's outflow is ~3 D weaker).
--linear compares with the linear n = 2 flow of the sphere instead:
  3D: r = a (1 + e P2(cos t)), e = 4 D / 3, f = -(4 sigma e / a) P2(cos t) n delta(r - a);
  2D: r = a (1 + e cos 2t),    e = D,       f = -(3 sigma e / a) cos 2t n delta(r - a),
D = (L - B) / (L + B) from the second moments.  Unbounded, that flow's interface speed at the
pole is 12/105 f a / mu (3D) and f a / (6 mu) (2D), the units the speeds are printed in.  The
Stokes field is interpolated (multilinear, periodic) to every SPH particle, and the radial
velocities u_r = u . (x - c) / |x - c| of both are averaged over the same particles in bins of
r / a and of the polar angle t from the drop's long axis (pole |cos t| > 0.9, mid 0.45-0.75,
equator < 0.3).

Also printed: the n = 2 projection of u_r over the interface shell |r / a - 1| < 0.15 (the
least-squares amplitude of u_r = A P2(cos t), or A cos 2t), SPH over Stokes; and with --drive
(CSF runs) the rate of the drop's moment parted by the reciprocal theorem (drive()).

    scripts/in-env python scripts/relaxing_drop_flow.py runs/relax/cube10/snap_00001.h5 [--grid 192] [--width 0.025] [--linear] [--drive] [--json F]
"""
import argparse
import json
import sys

import h5py
import numpy as np
import yaml

SECTORS = (("pole", 0.9, 1.01), ("mid", 0.45, 0.75), ("equator", 0.0, 0.3))
R_EDGES = np.array([0.0, 0.4, 0.6, 0.8, 0.9, 1.0, 1.1, 1.2, 1.4, 1.7, 2.0])


class SnapshotError(ValueError):
    pass


def mode_shape(dim, ct):
    """The angular shape of the n = 2 mode: P2(cos t) in 3D, cos 2t in 2D."""
    return 0.5 * (3 * ct * ct - 1) if dim == 3 else 2 * ct * ct - 1


def stokes_grid(dim, L, M, a, f0, width, mu, with_force=False):
    """The periodic Stokes velocity on an M^dim grid of the box [0, L)^dim, the drop at the centre
    L / 2 with its long axis along x: returns (u with shape (dim, M, ..., M), grid spacing)
    [, and the force density on the grid, same shape]."""
    dxg = L / M
    x1 = (np.arange(M) - M // 2) * dxg  # the centre L / 2 is a grid node
    X = np.meshgrid(*([x1] * dim), indexing="ij")
    r = np.sqrt(sum(c * c for c in X))
    rs = np.where(r > 0, r, 1.0)
    ct = X[0] / rs
    shell = np.exp(-0.5 * ((r - a) / width) ** 2) / (np.sqrt(2 * np.pi) * width)
    amp = f0 * mode_shape(dim, ct) * shell
    F = [np.where(r > 0, amp * c / rs, 0.0) for c in X]
    u = stokes_solve(np.array(F), dxg, mu)
    if with_force:
        return u, dxg, np.array(F)
    return u, dxg


def stokes_solve(F, dxg, mu):
    """The periodic Stokes velocity of the force density F (dim, M, ..., M) on the grid of
    spacing dxg: u_k = (I - k k / k^2) F_k / (mu k^2), the mean flow zero."""
    dim, M = F.shape[0], F.shape[1]
    k1 = 2 * np.pi * np.fft.fftfreq(M, d=dxg)
    K = np.meshgrid(*([k1] * dim), indexing="ij")
    k2 = sum(k * k for k in K)
    k2[(0,) * dim] = 1.0
    Fk = [np.fft.fftn(f) for f in F]
    kf = sum(k * f for k, f in zip(K, Fk)) / k2
    u = []
    for k, f in zip(K, Fk):
        uk = (f - k * kf) / (mu * k2)
        uk[(0,) * dim] = 0.0
        u.append(np.fft.ifftn(uk).real)
    return np.array(u)


def moment_test_field(dim, L, M, A, B, width, mu):
    """w, the periodic Stokes flow of the body force grad(q) chi on the drop (the spheroid or
    ellipse of semi-axes A along x and B, at the grid's centre node, its indicator chi smoothed
    by a tanh of width `width`); the projection removes grad(q chi), so w is the flow of the
    surface force q n delta on the drop's own surface: by the reciprocal theorem
    dQ/dt = int f . w for any force f on a Stokes fluid (drive's docstring)."""
    dxg = L / M
    x1 = (np.arange(M) - M // 2) * dxg
    X = np.meshgrid(*([x1] * dim), indexing="ij")
    ax = [A] + [B] * (dim - 1)
    Fimp = 1.0 - sum((c / s_) ** 2 for c, s_ in zip(X, ax))
    grad = 2.0 * np.sqrt(sum(c * c / s_ ** 4 for c, s_ in zip(X, ax)))
    chi = 0.5 * (1.0 + np.tanh(Fimp / np.maximum(grad, 1e-12) / width))
    gq = [2.0 * X[0] * chi] + [(-1.0 if dim == 3 else -2.0) * c * chi for c in X[1:]]
    return stokes_solve(np.array(gq), dxg, mu), dxg


def _surface(dim, A, B, n=4000):
    """Quadrature of the spheroid / ellipse surface (A along x): points (in the x-y plane; in 3D
    y > 0 is the distance from the axis), outward normals, total curvature, area elements."""
    t = (np.arange(n) + 0.5) * (np.pi if dim == 3 else 2 * np.pi) / n
    dt = t[1] - t[0]
    x, y = A * np.cos(t), B * np.sin(t)
    dsd = np.sqrt((A * np.sin(t)) ** 2 + (B * np.cos(t)) ** 2)
    nrm = np.column_stack([B * np.cos(t) / dsd, A * np.sin(t) / dsd])
    k1 = A * B / dsd ** 3
    if dim == 3:
        kap = k1 + A / (B * dsd)  # meridional + azimuthal curvature
        dA = 2 * np.pi * y * dsd * dt
        pts = np.column_stack([x, y, np.zeros_like(x)])
    else:
        kap = k1
        dA = dsd * dt
        pts = np.column_stack([x, y])
    return pts, nrm, kap, dA


def sharp_rate(dim, A, B, w, dxg, sigma, n=4000):
    """int f . w over the drop's surface for the sharp capillary force f = -sigma (kappa - mean)
    n delta of the spheroid / ellipse (A along x): the sharp interface's Stokes rate of Q for
    this very shape, to all orders in the deformation (the mean curvature's constant part has
    no power against the divergence-free w; taking it out leaves the quadrature's error out)."""
    pts, nrm, kap, dA = _surface(dim, A, B, n)
    nx, ny = nrm[:, 0], nrm[:, 1]
    wv = interpolate(w, dxg, pts)
    wn = wv[:, 0] * nx + wv[:, 1] * ny
    kbar = float((kap * dA).sum() / dA.sum())
    return float((-sigma * (kap - kbar) * wn * dA).sum())


def interpolate(u, dxg, rel):
    """Multilinear periodic interpolation of the grid field u (dim, M, ...) at offsets rel (n, dim)
    from the drop centre (grid node M // 2)."""
    dim, M = u.shape[0], u.shape[1]
    s = rel / dxg + M // 2
    i0 = np.floor(s).astype(int)
    fr = s - i0
    out = np.zeros((rel.shape[0], dim))
    for corner in range(2 ** dim):
        bits = [(corner >> d) & 1 for d in range(dim)]
        w = np.ones(rel.shape[0])
        idx = []
        for d, b in enumerate(bits):
            w *= fr[:, d] if b else 1 - fr[:, d]
            idx.append((i0[:, d] + b) % M)
        out += w[:, None] * u[(slice(None),) + tuple(idx)].T
    return out


def read_snapshot(path):
    with h5py.File(path, "r") as f:
        cfg = yaml.safe_load(f.attrs["config"])
        x = f["x"][...]
        v = f["v"][...]
        phase = f["phase"][...]
        kind = f["kind"][...] if "kind" in f else np.zeros(len(x), dtype=np.int8)
        t = float(f.attrs.get("time", 0.0))
    dim = int(cfg.get("dim", 3))
    dom = cfg["domain"]
    lo, hi = np.array(dom["lo"], float), np.array(dom["hi"], float)
    if not all(dom.get("periodic", [False] * dim)) or not np.allclose(hi - lo, hi[0] - lo[0]):
        raise SnapshotError(f"{path}: a fully periodic square or cube is expected "
                            "(scripts/relaxing_drop2d.yaml, scripts/relaxing_drop_cube.yaml)")
    mus = {k: float(p["mu"]) for k, p in cfg["phases"].items()}
    liquid = cfg["interface"]["liquid"]
    drop_index = list(cfg["phases"]).index(liquid)
    mu_d = mus.pop(liquid)
    mu_m = list(mus.values())[0]
    if abs(mu_d / mu_m - 1.0) > 1e-12:
        raise SnapshotError(f"{path}: viscosity ratio {mu_d / mu_m:g}; the comparison's Stokes flow "
                            "needs lam = 1 (one uniform fluid)")
    fluid = kind == 0
    return dict(cfg=cfg, dim=dim, t=t, L=float(hi[0] - lo[0]), lo=lo, x=x[fluid, :dim],
                v=v[fluid, :dim], drop=phase[fluid] == drop_index, mu=mu_m,
                sigma=float(cfg["interface"]["sigma"]), dx=float(cfg["resolution"]["dx"]))


def drop_shape(x, dim, dx):
    """Centre, long axis, equivalent radius and D of the drop particles (equal volumes dx^dim)."""
    c = x.mean(axis=0)
    r = x - c
    S = r.T @ r / len(x)
    ev, evec = np.linalg.eigh(S)
    e1 = evec[:, -1]
    # uniform ellipse / ellipsoid: the second moment along a semi-axis A is A^2 / (dim + 2)
    A = np.sqrt((dim + 2) * ev[-1])
    B = np.sqrt((dim + 2) * ev[:-1].mean())
    V = len(x) * dx ** dim
    a = np.sqrt(V / np.pi) if dim == 2 else (3 * V / (4 * np.pi)) ** (1 / 3)
    return c, e1, a, (A - B) / (A + B)


def spheroid_axes(rel, drop, a, dim):
    """Semi-axes (A along the long axis x of rel, B) of the uniform spheroid / ellipse with the
    drop particles' second moments, scaled to the drop's volume (A B^(dim-1) = a^dim)."""
    ev = np.sort(np.linalg.eigvalsh((rel[drop].T @ rel[drop]) / drop.sum()))
    A, B = np.sqrt((dim + 2) * ev[-1]), np.sqrt((dim + 2) * ev[:-1].mean())
    s_ = (a ** dim / (A * B ** (dim - 1))) ** (1.0 / dim)
    return A * s_, B * s_


def spheroid_stokes(dim, L, M, A, B, width, sigma, mu):
    """The periodic Stokes flow of the sharp capillary force of the spheroid / ellipse (A along x,
    at the grid's centre node): f = sigma (kappa - mean) grad(chi), chi the indicator smoothed by
    a tanh of width `width`, kappa the curvature of the level sets of
    1 - (x/A)^2 - (r_perp/B)^2 (exact on the surface), grad(chi) spectral (its constant-kappa part
    is then a gradient, which the projection removes exactly)."""
    dxg = L / M
    x1 = (np.arange(M) - M // 2) * dxg
    X = np.meshgrid(*([x1] * dim), indexing="ij")
    ax = [A] + [B] * (dim - 1)
    Fimp = 1.0 - sum((c / s_) ** 2 for c, s_ in zip(X, ax))
    g = [c / s_ ** 2 for c, s_ in zip(X, ax)]
    gn = np.maximum(np.sqrt(sum(gi * gi for gi in g)), 1e-12)
    kap = sum(1.0 / s_ ** 2 for s_ in ax) / gn - sum(gi * gi / s_ ** 2 for gi, s_ in zip(g, ax)) / gn ** 3
    chi = 0.5 * (1.0 + np.tanh(Fimp / (2.0 * gn) / width))
    _, _, kk, dA = _surface(dim, A, B)
    kbar = float((kk * dA).sum() / dA.sum())
    k1 = 2 * np.pi * np.fft.fftfreq(M, d=dxg)
    K = np.meshgrid(*([k1] * dim), indexing="ij")
    ck = np.fft.fftn(chi)
    f = np.array([sigma * (kap - kbar) * np.fft.ifftn(1j * k * ck).real for k in K])
    return stokes_solve(f, dxg, mu), dxg


def compare(snap, grid=None, width=0.025, linear=False):
    dim, L = snap["dim"], snap["L"]
    grid = grid or (192 if dim == 3 else 1024)
    c, e1, a, D = drop_shape(snap["x"][snap["drop"]], dim, snap["dx"])
    eps = 4 * D / 3 if dim == 3 else D
    f0 = -(4.0 if dim == 3 else 3.0) * snap["sigma"] * eps / a
    u_unb = abs((12.0 / 105.0 if dim == 3 else 1.0 / 6.0) * f0 * a / snap["mu"])
    # rotate the particles so the long axis is x (the grid's Stokes drop is along x)
    R = _frame(e1, dim)
    rel = snap["x"] - c
    rel -= L * np.round(rel / L)
    rel = rel @ R.T
    vel = (snap["v"] - snap["v"].mean(axis=0)) @ R.T
    if linear:
        u, dxg = stokes_grid(dim, L, grid, a, f0, width * a, snap["mu"])
    else:
        A, B = spheroid_axes(rel, snap["drop"], a, dim)
        u, dxg = spheroid_stokes(dim, L, grid, A, B, width * a, snap["sigma"], snap["mu"])
    if width * a < dxg:
        print(f"relaxing_drop_flow: note: the width {width:g} a is under one grid spacing "
              f"({dxg / a:.3g} a): the shell is under-resolved", file=sys.stderr)
    us = interpolate(u, dxg, rel)
    r = np.linalg.norm(rel, axis=1)
    rs = np.where(r > 0, r, 1.0)
    ur_sph = (vel * rel).sum(axis=1) / rs / u_unb
    ur_st = (us * rel).sum(axis=1) / rs / u_unb
    act = abs(rel[:, 0]) / rs
    rows = []
    for lo_r, hi_r in zip(R_EDGES[:-1], R_EDGES[1:]):
        row = dict(r0=float(lo_r), r1=float(hi_r))
        inr = (r / a >= lo_r) & (r / a < hi_r)
        for name, c0, c1 in SECTORS:
            m = inr & (act >= c0) & (act < c1)
            row[name] = None if m.sum() == 0 else dict(
                n=int(m.sum()), sph=float(ur_sph[m].mean()), stokes=float(ur_st[m].mean()))
        rows.append(row)
    shell = abs(r / a - 1) < 0.15
    P = mode_shape(dim, act[shell] * np.sign(rel[shell, 0]))
    A_sph = float((P * ur_sph[shell]).sum() / (P * P).sum())
    A_st = float((P * ur_st[shell]).sum() / (P * P).sum())
    return dict(t=snap["t"], dim=dim, L_over_a=L / a, a=float(a), D=float(D), grid=grid,
                width=width, reference="linear n = 2 shell" if linear else "the spheroid's sharp force", u_unbounded=float(u_unb), rows=rows,
                mode2=dict(sph=A_sph, stokes=A_st, ratio=A_sph / A_st))


def particle_forces(path):
    """The SPH forces m_i a_i on every fluid particle of the snapshot, from psph's own solver:
    the run's config rebuilt, the snapshot's positions and velocities put in (by gid), the
    accelerations evaluated three times: with sigma, with 2 sigma, and with sigma at rest.
    The CSF forms are linear in sigma and the viscous force in v (the pressure depends on
    neither), so the differences part the force into its capillary, pressure and viscous
    pieces.  Returns a dict of the three (n, dim) arrays, in the snapshot's fluid order."""
    import copy

    from psph.config import validate
    from psph.parallel.comm import serial
    from psph.simulation import Simulation

    with h5py.File(path, "r") as f:
        cfg = yaml.safe_load(f.attrs["config"])
        gid, x, v, kind = f["gid"][...], f["x"][...], f["v"][...], f["kind"][...]
    if cfg["interface"]["model"] != "csf":
        raise SnapshotError(f"{path}: --drive needs a csf run (the diffuse force is not linear in sigma)")
    cfg["output"] = {**cfg.get("output", {}), "dir": None}
    fluid = kind == 0
    gid, x, v = gid[fluid], x[fluid], v[fluid]
    order = np.argsort(gid)
    out = []
    for scale, moving in ((1.0, True), (2.0, True), (1.0, False)):
        c = copy.deepcopy(cfg)
        c["interface"]["sigma"] = float(c["interface"]["sigma"]) * scale
        sim = Simulation(validate(c), serial())
        P = sim.P
        dim = sim.model.dim
        pg = P.real("gid")
        if not np.array_equal(np.sort(pg[P.real("kind") == 0]), gid[order]):
            raise SnapshotError(f"{path}: the config's particles are not the snapshot's (gids differ)")
        where = np.searchsorted(gid[order], pg)
        P.real("x")[:] = x[order][where][:, :dim]
        P.real("v")[:] = v[order][where][:, :dim] if moving else 0.0
        sim._begin_step()
        a = np.zeros((P.n_real, dim))
        sim.solver.evaluate(P, a, np.zeros(P.n_real), None)
        F = P.real("m")[:, None] * a
        back = np.argsort(pg)[np.searchsorted(np.sort(pg), gid)]
        out.append(F[back])
    F1, F2, F0 = out
    cap = F2 - F1
    return dict(capillary=cap, pressure=F0 - cap, viscous=F1 - F0)


def moment(snap):
    """The drop's frame and moment: (a, rotation R onto the long axis, particle offsets from the
    centre in that frame, Q = sum_drop V q, its rate sum_drop V grad q . v)."""
    dim, L = snap["dim"], snap["L"]
    c, e1, a, _ = drop_shape(snap["x"][snap["drop"]], dim, snap["dx"])
    R = _frame(e1, dim)
    rel = snap["x"] - c
    rel -= L * np.round(rel / L)
    rel = rel @ R.T
    vel = (snap["v"] - snap["v"].mean(axis=0)) @ R.T
    d = snap["drop"]
    q = rel[:, 0] ** 2 - ((rel[:, 1] ** 2 + rel[:, 2] ** 2) / 2 if dim == 3 else rel[:, 1] ** 2)
    gq = rel.copy()
    gq[:, 0] *= 2.0
    gq[:, 1:] *= -1.0 if dim == 3 else -2.0
    V = snap["dx"] ** dim
    return a, R, rel, float(q[d].sum()) * V, float((gq[d] * vel[d]).sum()) * V


def drive(snap, forces, grid=None, width=0.025):
    """The rate of the drop's moment Q = sum_drop V q(x), q = x^2 - (y^2 + z^2) / 2 (2D x^2 - y^2)
    in the drop's frame, parted by the reciprocal theorem.  Let w be the periodic Stokes flow of
    the surface force q n delta on the drop's surface (the spheroid / ellipse of its second
    moments; moment_test_field).  For any divergence-free u, int mu lap(u) . w =
    -int u . q n delta = -dQ/dt, so the momentum balance tested with w reads
    dQ/dt = P_cap + P_p - P_inertia, P_X = sum_i F_X,i . w(x_i) (the pressure's P_p is 0 for an
    incompressible fluid).  Printed, each against the sharp
    force's Stokes rate P_sharp = int f_sharp . w for the same shape (sharp_rate; -Q / tau_box
    as D -> 0, sharp_over_linear the ratio at the drop's D):
      drive = P_cap / P_sharp      the SPH capillary force against the sharp one (its
                                   amplitude and its spread across the interface);
      pressure = P_p / P_sharp, inertia = (P_cap + P_p + P_visc) / P_sharp (sum_i m_i a_i . w);
      viscous = rate / (-P_visc)   the SPH viscous force's dissipation against the exact
                                   operator's for the run's own velocity (1: exact; > 1: the
                                   SPH fluid moves faster than its viscous force says);
    rate / P_sharp = (drive + pressure - inertia) x viscous, the drop's tau_box / tau."""
    dim, L = snap["dim"], snap["L"]
    grid = grid or (192 if dim == 3 else 1024)
    a, R, rel, Q, rate = moment(snap)
    # the drop as the spheroid of its second moments, scaled to its volume
    A, B = spheroid_axes(rel, snap["drop"], a, dim)
    w, dxg = moment_test_field(dim, L, grid, A, B, width * a, snap["mu"])
    sharp = sharp_rate(dim, A, B, w, dxg, snap["sigma"])
    # the linear theory's rate (-Q / tau_box for the box's n = 2 flow on the sphere; the
    # amplitude e from Q = 4 pi a^5 e / 5 in 3D, pi a^4 e in 2D): the limit of sharp as D -> 0
    eps = 5 * Q / (4 * np.pi * a ** 5) if dim == 3 else Q / (np.pi * a ** 4)
    f0 = -(4.0 if dim == 3 else 3.0) * snap["sigma"] * eps / a
    ws, _, fw = stokes_grid(dim, L, grid, a, a * a, width * a, snap["mu"], with_force=True)
    linear = float((fw * ws).sum()) * dxg ** dim * f0 / (a * a)
    wx = interpolate(w, dxg, rel)
    P = {k: float(((F @ R.T) * wx).sum()) for k, F in forces.items()}
    cap, pre, vis = P["capillary"], P["pressure"], P["viscous"]
    return dict(Q=Q, A=float(A), B=float(B), sharp_over_linear=sharp / linear, rate=rate, sharp_stokes_rate=sharp, rate_over_stokes=rate / sharp,
                drive=cap / sharp, pressure=pre / sharp, inertia=(cap + pre + vis) / sharp,
                viscous=rate / -vis if vis != 0.0 else float("nan"),  # (nan at rest)
                net_force=float(np.abs(forces["capillary"].sum(axis=0)).max()
                                / np.abs(forces["capillary"]).sum(axis=1).max()))


def sharp_decay(dim, L, D, grid=None, width=0.025):
    """The sharp drop's decay rate of D at the deformation D (lam = 1, a = mu = sigma = 1) in the
    periodic box of side L radii, in units of the unbounded linear rate 1 / tau_Stokes: the
    spheroid's (ellipse's) Stokes rate of Q over the linear -Q / tau_Stokes, divided by
    d ln Q / d ln D at fixed volume.  -> the box factor of periodic_stokes_mode2 as D -> 0;
    below it at finite D in 3D (0.88 x it at D = 0.09 in the 4a cube, docs/validation.md
    "Session 43"): the reference a run's tau / tau_Stokes is to be read against."""
    grid = grid or (192 if dim == 3 else 1024)

    def axes(d):
        r = (1 + d) / (1 - d)
        A = r ** ((dim - 1) / dim)
        return A, A / r

    def lnQ(d):
        A, B = axes(d)
        return np.log(A * A - B * B)  # the volume is fixed: Q = V (A^2 - B^2) / (dim + 2)

    h = 1e-4 * D
    dlnQ_dlnD = (lnQ(D + h) - lnQ(D - h)) / (np.log(D + h) - np.log(D - h))
    A, B = axes(D)
    w, dxg = moment_test_field(dim, L, grid, A, B, width, 1.0)
    sharp = sharp_rate(dim, A, B, w, dxg, 1.0)
    V = np.pi if dim == 2 else 4 * np.pi / 3
    Q = V * (A * A - B * B) / (dim + 2)
    tau = 2.0 if dim == 2 else 2.1875
    return float(sharp / (-Q / tau) / dlnQ_dlnD)


def _frame(e1, dim):
    if dim == 3:
        v = np.eye(3)[np.argmin(abs(e1))]
        e2 = v - (v @ e1) * e1
        e2 /= np.linalg.norm(e2)
        return np.array([e1, e2, np.cross(e1, e2)])
    return np.array([e1, [-e1[1], e1[0]]])


def report(res, path):
    print(f"{path}: t = {res['t']:.4f}, {res['dim']}D box of side {res['L_over_a']:.3f} a, "
          f"D = {res['D']:.5f}; u_r in units of the unbounded Stokes pole speed {res['u_unbounded']:.4g} "
          f"(Stokes: {res['reference']}, smoothed by {res['width']:g} a on a {res['grid']}^{res['dim']} grid)")
    print("  r/a        " + "".join(f"{n:>26s}" for n, _, _ in SECTORS))
    print("             " + "".join(f"{'SPH':>9s}{'Stokes':>9s}{'n':>8s}" for _ in SECTORS))
    for row in res["rows"]:
        cells = []
        for name, _, _ in SECTORS:
            c = row[name]
            cells.append(" " * 26 if c is None else f"{c['sph']:9.3f}{c['stokes']:9.3f}{c['n']:8d}")
        print(f"  {row['r0']:.1f}-{row['r1']:.1f}    " + "".join(cells))
    m = res["mode2"]
    print(f"  n = 2 part of u_r on the shell |r/a - 1| < 0.15: SPH {m['sph']:.4f}, Stokes {m['stokes']:.4f}, "
          f"ratio {m['ratio']:.3f}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("snapshots", nargs="+")
    ap.add_argument("--grid", type=int, default=None, help="FFT grid points per side (default 192 in 3D, 1024 in 2D)")
    ap.add_argument("--width", type=float, default=0.025, help="the Stokes force's Gaussian width, in radii")
    ap.add_argument("--linear", action="store_true",
                    help="compare with the linear n = 2 flow of the sphere (default: the flow of the "
                         "sharp force of the spheroid with the drop's second moments)")
    ap.add_argument("--drive", action="store_true",
                    help="also split the rate into the SPH force's drive and the fluid's response "
                         "(evaluates psph's capillary force on the snapshot; csf runs)")
    ap.add_argument("--json")
    args = ap.parse_args(argv)
    if (args.grid is not None and args.grid < 16) or args.width <= 0:
        ap.error("--grid must be >= 16 and --width > 0")
    out = {}
    for path in args.snapshots:
        try:
            snap = read_snapshot(path)
        except SnapshotError as e:
            print(f"relaxing_drop_flow: {e}", file=sys.stderr)
            return 2
        except (OSError, KeyError) as e:  # not an HDF5 file, or not a psph snapshot
            print(f"relaxing_drop_flow: {path}: not a psph snapshot ({e})", file=sys.stderr)
            return 2
        res = compare(snap, args.grid, args.width, args.linear)
        report(res, path)
        if args.drive:
            try:
                dr = drive(snap, particle_forces(path), args.grid, args.width)
            except (SnapshotError, KeyError, ValueError) as e:
                print(f"relaxing_drop_flow: {e}", file=sys.stderr)
                return 2
            print(f"  moment rate / the sharp spheroid's Stokes rate in the box {dr['rate_over_stokes']:.3f} = (drive {dr['drive']:.3f} "
                  f"+ pressure {dr['pressure']:+.3f} - inertia {dr['inertia']:+.3f}) x viscous {dr['viscous']:.3f}; "
                  f"net capillary force {dr['net_force']:.1e} of the largest; the sharp rate of this shape "
                  f"{dr['sharp_over_linear']:.3f} x the linear -Q / tau_box")
            res["drive"] = dr
        out[path] = res
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(out, fh, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
