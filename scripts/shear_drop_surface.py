"""Shear drop: the drop's shape from its interface, beside the second moments of
its particles, and the flow at its surface, from a run's snapshots.

    scripts/in-env python scripts/shear_drop_surface.py RUN_DIR [--every K] [--json FILE]

RUN_DIR is the ``--out`` folder of a ``configs/shear_drop.yaml`` run (its
``snap_*.h5`` and ``config.resolved.yaml``; the snapshots need the fields x, v,
kind, phase).  For each snapshot it prints

* ``D_mom``: D from the second moments of all the drop's particles (what
  drops.csv writes: an ellipsoid of uniform density has semi-axes sqrt(5 l),
  l the tensor's eigenvalues), and ``D_big`` the same from the largest
  connected piece only (stripped particles raise the moments without the
  drop's shape changing);
* ``D_srf``: D of the ellipsoid fitted to the interface points, the midpoints
  of the drop-matrix pairs closer than 1.1 dx (the particle interface itself,
  whatever the particles inside do), by least squares of (x-c)^T A (x-c) = 1;
* ``D_grid``: D from the second moments of the grid cells (spacing dx/4) where
  the particles' Shepard-averaged colour (Wendland C2, support 2 dx) exceeds
  1/2: the interface's shape with the interior weighted uniformly;
* ``d_out`` / ``m_in``: the drop particles farther than 0.75 dx outside the
  fitted surface, and the matrix particles farther than 0.75 dx inside it
  (a sharp interface has none: the labels of the two phases mixing over the
  run would show here);
* ``un``: the rms normal velocity of the interface points relative to the drop
  (the fitted ellipsoid's normal; a steady shape has un -> 0 against the
  tangential tank-treading speed ``ut``, both in units of G a).

* with ``--stiffness``, ``K``: the capillary force's restoring power on the run's own
  arrangement against the sharp interface's.  The scene is rebuilt from the run's
  config.resolved.yaml, its particles put where the snapshot has them (by gid), and
  the capillary acceleration taken as a(2 sigma) - a(sigma) (the pressure and viscous
  forces, the same in both, cancel); its power on the pure strain
  u = e_L (e_L.x') - e_B (e_B.x') about the drop (e_L, e_B its major and minor axes in
  the flow-gradient plane, from the grid colour) against -sigma dA/d(eps), A the area
  of the ellipsoid with the grid colour's semi-axes strained alike (the surface
  energy's rate).  K = 1 for a sharp interface; session 15's lattice stiffness is the
  same measure on a drop cut from the lattice.  Two force evaluations a snapshot.
  ``--stiffness-set KEY=VALUE`` (repeatable) measures another capillary force on the
  same arrangement (e.g. ``interface.curvature_widths=[2.2,2.8]``, or
  ``resolution.h_factor=2.2`` for one wider width; the walls keep the run's layers):
  session 48 found the narrow widths' K falling on a sheared arrangement that leaves a
  2.2 dx one unchanged.

Why: the drop's D rises slowly after G t = 2 in every run so far (session 34,
39); the second moments see the whole set of drop particles, so this separates
a change of the interface's shape from a rearrangement inside it or particles
leaving it.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import yaml

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from psph.diagnostics.bubbles import connected_components  # noqa: E402
from psph.io.snapshot import read_snapshot  # noqa: E402
from psph.kernels.neighbours import build_neighbour_list  # noqa: E402

import numba  # noqa: E402


@numba.njit  # (no cache: the tests load this file under another module name)
def _splat(d, c, lo, g, shape, R, num, den):
    """Shepard colour on a grid: num += W c, den += W for every particle within R
    of a node (Wendland C2 weight of support R)."""
    nx, ny, nz = shape
    r = int(np.ceil(R / g)) + 1
    for p in range(d.shape[0]):
        ix = int(np.floor((d[p, 0] - lo[0]) / g))
        iy = int(np.floor((d[p, 1] - lo[1]) / g))
        iz = int(np.floor((d[p, 2] - lo[2]) / g))
        for i in range(max(ix - r, 0), min(ix + r + 1, nx)):
            for j in range(max(iy - r, 0), min(iy + r + 1, ny)):
                for k in range(max(iz - r, 0), min(iz + r + 1, nz)):
                    dx_ = lo[0] + i * g - d[p, 0]
                    dy_ = lo[1] + j * g - d[p, 1]
                    dz_ = lo[2] + k * g - d[p, 2]
                    q = np.sqrt(dx_ * dx_ + dy_ * dy_ + dz_ * dz_) / R
                    if q < 1.0:
                        w = (1.0 - q) ** 4 * (1.0 + 4.0 * q)
                        num[i, j, k] += w * c[p]
                        den[i, j, k] += w


def grid_D(d_all, isd, dx, a):
    """D of the region where the particles' Shepard-averaged colour exceeds 1/2,
    sampled on a grid of spacing dx/4 (support 2 dx): the interface's shape, with
    every interior point weighted alike whatever the particles inside do."""
    ii, g = _grid_inside(d_all, isd, dx, a)
    return moments_D(ii, np.ones(len(ii)), g)


def grid_axes(d_all, isd, dx, a):
    """(semi-axes, axes as columns, centre) of the grid colour's region, from its second
    moments (an ellipsoid's semi-axes are sqrt(5 l))."""
    ii, g = _grid_inside(d_all, isd, dx, a)
    c = ii.mean(axis=0)
    d = ii - c
    w, E = np.linalg.eigh(d.T @ d / len(d) + g * g / 12.0 * np.eye(3))
    return np.sqrt(5.0 * np.clip(w, 0.0, None)), E, c


def _grid_inside(d_all, isd, dx, a):
    g = dx / 4.0
    ext = np.array([2.0 * a, 2.0 * a, 1.5 * a])
    lo = -ext
    shape = tuple(int(v) for v in np.ceil(2 * ext / g) + 1)
    sel = np.all(np.abs(d_all) < ext + 2.5 * dx, axis=1)
    num = np.zeros(shape)
    den = np.zeros(shape)
    _splat(np.ascontiguousarray(d_all[sel]), isd[sel].astype(np.float64), lo, g, shape, 2.0 * dx, num, den)
    inside = (den > 0) & (num > 0.5 * den)
    return np.argwhere(inside).astype(float) * g + lo, g


def ellipsoid_area(a, b, c, n=160):
    """Area of the ellipsoid with semi-axes a, b, c (Gauss-Legendre in cos(theta), n x 2n
    nodes: 1e-12 relative for the shapes here)."""
    u, wu = np.polynomial.legendre.leggauss(n)
    ph = (np.arange(2 * n) + 0.5) * np.pi / n
    U, P = np.meshgrid(u, ph, indexing="ij")
    s = np.sqrt(1.0 - U * U)
    f = np.sqrt((b * c * s * np.cos(P)) ** 2 + (a * c * s * np.sin(P)) ** 2 + (a * b * U) ** 2)
    return float((f * wu[:, None]).sum() * (np.pi / n))


class CapillaryStiffness:
    """K of a snapshot's arrangement (module docstring, --stiffness)."""

    def __init__(self, run: Path, overrides=()):
        """overrides (`--stiffness-set`): config keys set for the measure, e.g.
        interface.curvature_widths=[2.2,2.8]: K of another capillary force on the run's own
        arrangement.  The walls keep the run's layer count (the particles must be the run's)."""
        import yaml as _yaml

        from psph.config import apply_override, load, validate
        from psph.model import build_model
        from psph.scene import wall_layers

        path = run / "config.resolved.yaml"
        self.cfg = load(str(path))
        if overrides:
            m = build_model(self.cfg)
            raw = _yaml.safe_load(path.read_text())
            for w in raw.get("walls") or []:
                w["layers"] = wall_layers(m, int(w.get("layers") or 0))
            for o in overrides:
                apply_override(raw, o)
            self.cfg = validate(raw, source=str(path))
        if self.cfg["interface"]["model"] != "csf":
            raise SystemExit(f"{run}: --stiffness is for the csf model (the diffuse colour would "
                             f"relax differently between the two evaluations)")

    def _accel(self, X, scale):
        import copy

        from psph.parallel.comm import serial
        from psph.simulation import Simulation

        c = copy.deepcopy(self.cfg)
        c["interface"]["sigma"] = c["interface"]["sigma"] * scale
        sim = Simulation(c, serial())
        P = sim.P
        P.real("x")[:] = X[P.real("gid")]
        P.real("v")[:] = 0.0
        sim._begin_step()
        acc = np.zeros((P.n_real, sim.model.dim))
        sim.solver.evaluate(P, acc, np.zeros(P.n_real), None)
        return sim, acc

    def __call__(self, gid, x) -> float:
        X = np.zeros((int(gid.max()) + 1, 3))
        X[gid] = x
        sim, a1 = self._accel(X, 1.0)
        _, a2 = self._accel(X, 2.0)
        P = sim.P
        xs, fl, m = P.real("x"), P.real("kind") == 0, P.real("m")
        isd = fl & (P.real("phase") == sim.model.liquid)
        dom = self.cfg["domain"]
        L = np.asarray(dom["hi"], float) - np.asarray(dom["lo"], float)
        d = xs - xs[isd].mean(axis=0)
        for k in range(3):
            if dom["periodic"][k]:
                d[:, k] -= L[k] * np.round(d[:, k] / L[k])
        semi, E, c = grid_axes(d[fl], isd[fl], sim.model.dx, float(self.cfg["params"]["a"]))
        d = d - c
        iW = int(np.argmax(np.abs(E[2, :])))
        rest = [i for i in range(3) if i != iW]
        iL, iB = (rest[1], rest[0]) if semi[rest[1]] >= semi[rest[0]] else (rest[0], rest[1])
        eL, eB = E[:, iL], E[:, iB]
        u = np.outer(d @ eL, eL) - np.outer(d @ eB, eB)
        power = float((m[fl, None] * (a2 - a1)[fl] * u[fl]).sum())
        e = 1e-4
        dA = (ellipsoid_area(semi[iL] * (1 + e), semi[iB] * (1 - e), semi[iW])
              - ellipsoid_area(semi[iL] * (1 - e), semi[iB] * (1 + e), semi[iW])) / (2 * e)
        exact = -sim.model.sigma * dA
        return power / exact if abs(exact) > 0 else float("nan")


def _unwrap_about(x, c, L, periodic):
    d = x - c
    for a in range(3):
        if periodic[a]:
            d[:, a] -= L[a] * np.round(d[:, a] / L[a])
    return d


def moments_D(d, vol, dx):
    """D and angle (deg) of the x-y plane from the second moments of the points d
    (centred), weighted by the volumes vol, with a particle's own dx^2/12, as
    psph.diagnostics.drops.shape_moments does."""
    c = (d * vol[:, None]).sum(axis=0) / vol.sum()
    d = d - c
    M = (d.T * vol) @ d / vol.sum() + dx * dx / 12.0 * np.eye(3)
    w, E = np.linalg.eigh(M)
    iW = int(np.argmax(np.abs(E[2, :])))
    rest = [i for i in range(3) if i != iW]
    semi = np.sqrt(5.0 * np.clip(w, 0, None))
    iL, iB = (rest[1], rest[0]) if semi[rest[1]] >= semi[rest[0]] else (rest[0], rest[1])
    L, B = semi[iL], semi[iB]
    e = E[:, iL]
    ang = np.degrees(np.arctan2(e[1], e[0]))
    ang = (ang + 90.0) % 180.0 - 90.0
    return (L - B) / (L + B), ang, L, B


def fit_ellipsoid(p):
    """Least-squares quadric p^T A p + b.p = 1 about the centroid (p already centred):
    returns A (3x3), the shift of the centre, and the ellipsoid's semi-axes / axes."""
    x, y, z = p.T
    Q = np.column_stack([x * x, y * y, z * z, 2 * x * y, 2 * x * z, 2 * y * z, x, y, z])
    coef, *_ = np.linalg.lstsq(Q, np.ones(len(p)), rcond=None)
    A = np.array([[coef[0], coef[3], coef[4]], [coef[3], coef[1], coef[5]], [coef[4], coef[5], coef[2]]])
    b = coef[6:]
    # (p - s)^T A (p - s) = k with s = -A^-1 b / 2, k = 1 + s^T A s
    s = -0.5 * np.linalg.solve(A, b)
    k = 1.0 + s @ A @ s
    A = A / k
    return A, s


def ellipsoid_D(A):
    w, E = np.linalg.eigh(A)
    semi = 1.0 / np.sqrt(np.clip(w, 1e-30, None))
    iW = int(np.argmax(np.abs(E[2, :])))
    rest = [i for i in range(3) if i != iW]
    iL, iB = (rest[0], rest[1]) if semi[rest[0]] >= semi[rest[1]] else (rest[1], rest[0])
    L, B = semi[iL], semi[iB]
    e = E[:, iL]
    ang = np.degrees(np.arctan2(e[1], e[0]))
    ang = (ang + 90.0) % 180.0 - 90.0
    return (L - B) / (L + B), ang, L, B, semi[iW]


def level(A, d):
    """Signed distance, to first order, of points d from the surface d^T A d = 1
    (positive outside): (f - 1) / |grad f|, f = d^T A d."""
    f = np.einsum("ni,ij,nj->n", d, A, d)
    g = 2.0 * d @ A
    return (f - 1.0) / np.linalg.norm(g, axis=1), g / np.linalg.norm(g, axis=1)[:, None]


def analyse(snap: Path, cfg: dict, stiffness: "CapillaryStiffness | None" = None) -> dict:
    try:
        data, attrs = read_snapshot(snap, ["x", "v", "rho", "kind", "phase"] + (["gid"] if stiffness else []))
    except KeyError as e:  # output.fields left one out
        raise SystemExit(f"{e.args[0]} (list them in output.fields)") from None
    p = cfg["params"]
    a, G = float(p["a"]), float(p["G"])
    dx = 2.0 * a / float(p["N"])
    lo = np.asarray(cfg["domain"]["lo"], float)
    hi = np.asarray(cfg["domain"]["hi"], float)
    L = hi - lo
    periodic = [bool(q) for q in cfg["domain"]["periodic"]]
    names = list(cfg["phases"].keys())
    drop_id = names.index(cfg["interface"].get("liquid", "drop"))
    fluid = data["kind"] == 0
    x = data["x"][fluid].astype(float)
    v = data["v"][fluid].astype(float)
    ph = data["phase"][fluid]
    rho = data["rho"][fluid].astype(float)
    isd = ph == drop_id
    xd = x[isd]
    # centre: the drop sits away from the periodic faces along z and x (its centroid
    # moves with the flow only as far as it drifts off y = 0); unwrap about the first
    # particle's circular mean
    c0 = np.array([np.angle(np.exp(2j * np.pi * (xd[:, k] - lo[k]) / L[k]).mean()) / (2 * np.pi) * L[k] + lo[k]
                   if periodic[k] else xd[:, k].mean() for k in range(3)])
    d_all = _unwrap_about(x, c0, L, periodic)
    dd = d_all[isd]
    c = dd.mean(axis=0)
    d_all -= c
    dd = d_all[isd]
    vol = 1.0 / rho[isd]  # m / rho, one mass per phase
    D_mom, ang_mom, Lm, Bm = moments_D(dd, vol, dx)
    lab = connected_components(dd, 1.5 * dx)
    big = lab == np.bincount(lab).argmax()
    D_big, _, _, _ = moments_D(dd[big], vol[big], dx)
    D_grid, ang_grid, _, _ = grid_D(d_all, isd, dx, a)
    # interface points: midpoints of drop-matrix pairs closer than 1.1 dx
    near = np.linalg.norm(d_all, axis=1) < 3.0 * a
    idx = np.nonzero(near)[0]
    xn = d_all[idx]
    off, nbr = build_neighbour_list(np.ascontiguousarray(xn), len(xn), len(xn), 1.1 * dx)
    rows = np.repeat(np.arange(len(xn)), np.diff(off))
    cols = nbr.astype(np.int64)
    dn = isd[idx]
    pair = dn[rows] & ~dn[cols]
    mid = 0.5 * (xn[rows[pair]] + xn[cols[pair]])
    A, s = fit_ellipsoid(mid)
    D_srf, ang_srf, Ls, Bs, Ws = ellipsoid_D(A)
    # particles on the wrong side of the fitted surface
    sd, _ = level(A, d_all[near] - s)
    dn_near = isd[near]
    drop_out = int(np.sum(dn_near & (sd > 0.75 * dx)))
    matrix_in = int(np.sum(~dn_near & (sd < -0.75 * dx)))
    resid = level(A, mid - s)[0]
    # velocity at the surface, relative to the drop's mean
    vm = v[isd].mean(axis=0)
    vmid = 0.5 * (v[near][rows[pair]] + v[near][cols[pair]]) - vm
    _, nrm = level(A, mid - s)
    un = np.sum(vmid * nrm, axis=1)
    ut = np.linalg.norm(vmid - un[:, None] * nrm, axis=1)
    K = stiffness(data["gid"], data["x"]) if stiffness else None
    return {"t": float(attrs.get("time", attrs.get("t"))), "n_drop": int(isd.sum()), "K": K,
            "largest_fraction": float(big.mean()), "D_mom": float(D_mom), "ang_mom": float(ang_mom),
            "D_big": float(D_big), "D_grid": float(D_grid), "ang_grid": float(ang_grid), "D_srf": float(D_srf), "ang_srf": float(ang_srf),
            "L_srf": float(Ls), "B_srf": float(Bs), "W_srf": float(Ws),
            "fit_rms_dx": float(np.sqrt(np.mean(resid ** 2)) / dx), "n_mid": int(len(mid)),
            "drop_out": drop_out, "matrix_in": matrix_in,
            "un_rms": float(np.sqrt(np.mean(un ** 2)) / (G * a)), "ut_rms": float(np.sqrt(np.mean(ut ** 2)) / (G * a))}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("run", type=Path)
    ap.add_argument("--every", type=int, default=1, help="every K-th snapshot")
    ap.add_argument("--stiffness", action="store_true",
                    help="also K, the capillary force's restoring power on each snapshot's arrangement (csf)")
    ap.add_argument("--stiffness-set", dest="stiffness_set", action="append", default=[], metavar="KEY=VALUE",
                    help="with --stiffness: a config key set for the measure only (repeatable), e.g. "
                         "interface.curvature_widths=[2.2,2.8]: another force's K on the run's arrangement")
    ap.add_argument("--json", type=Path)
    args = ap.parse_args(argv)
    if args.stiffness_set and not args.stiffness:
        raise SystemExit("--stiffness-set needs --stiffness")
    cfgf = args.run / "config.resolved.yaml"
    if not cfgf.is_file():
        raise SystemExit(f"{args.run}: no config.resolved.yaml")
    cfg = yaml.safe_load(cfgf.read_text())
    snaps = sorted(args.run.glob("snap_*.h5"))[:: args.every]
    if not snaps:
        raise SystemExit(f"{args.run}: no snap_*.h5")
    stiff = CapillaryStiffness(args.run, args.stiffness_set) if args.stiffness else None
    out = []
    print(f"{'G t':>6} {'D_mom':>7} {'D_big':>7} {'D_srf':>7} {'D_grid':>7} {'ang_m':>6} {'ang_g':>6} {'ang_s':>6} {'L_s':>6} {'B_s':>6} {'W_s':>6}"
          f" {'fit/dx':>6} {'frac':>6} {'d_out':>5} {'m_in':>5} {'un':>6} {'ut':>6}" + (f" {'K':>6}" if stiff else ""))
    for sn in snaps:
        r = analyse(sn, cfg, stiff)
        out.append(r)
        print(f"{r['t']:6.2f} {r['D_mom']:7.4f} {r['D_big']:7.4f} {r['D_srf']:7.4f} {r['D_grid']:7.4f} {r['ang_mom']:6.2f} {r['ang_grid']:6.2f} {r['ang_srf']:6.2f}"
              f" {r['L_srf']:6.3f} {r['B_srf']:6.3f} {r['W_srf']:6.3f} {r['fit_rms_dx']:6.3f} {r['largest_fraction']:6.4f}"
              f" {r['drop_out']:5d} {r['matrix_in']:5d} {r['un_rms']:6.3f} {r['ut_rms']:6.3f}" + (f" {r['K']:6.3f}" if stiff else ""))
    if args.json:
        args.json.write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
