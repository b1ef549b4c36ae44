r"""Drop diagnostics: the shape, position and speed of a dispersed drop
(``diagnostics.drop`` in the config), for the shear-drop and Poiseuille-drop
scenes and any other scene with one drop phase.

The pure functions work on plain arrays (tests use synthetic particle sets):

* :func:`unwrap` -- positions along periodic axes moved by whole box lengths
  to the image nearest a reference point (the previous centroid), so a drop
  straddling a periodic boundary is measured as one piece;
* :func:`shape_moments` -- volume V = sum m/rho, centroid (volume-weighted),
  velocity (mass-weighted mean), the second-moment tensor
  M = sum V_i (x_i - c)(x_i - c)^T / V + dx^2/12 I (the second term is each
  particle's own lattice cell: with it a lattice fill of an ellipse gives the
  ellipse's tensor), and from its eigenvalues the semi-axes of the ellipse
  (2D: a_k = sqrt(4 m_k)) or ellipsoid (3D: a_k = sqrt(5 m_k)) with the same
  tensor: L, B (and W in 3D), Taylor's deformation D = (L - B)/(L + B) and the
  angle of the major axis to the flow axis, in degrees, in the flow-gradient
  plane (NaN for a round drop, D < 1e-9).  In 3D L and B are the two axes closest to the flow-gradient plane
  (W is the one closest to the third, the vorticity axis);
* :func:`axial_extent` -- how far the drop reaches ahead of and behind its
  centroid along the flow axis (the tips): a drop carried by a Poiseuille
  flow turns into a bullet, pointed in front and flattened (then concave)
  behind (Griggs, Zinchenko & Davis 2007), a front-rear asymmetry that the
  second moments (D) do not see;
* :func:`periodic_components` -- connected components (the single-linkage
  finder of psph/diagnostics/bubbles.py) joined across periodic boundaries.

:class:`DropMonitor` is the run-time glue (run.py): every ``every`` seconds
of simulated time the drop particles (``phase``; with interface.model
diffuse the particles whose order parameter has that phase's sign, C > 0 for
interface.liquid, C < 0 for the other) are gathered to rank 0 through the
Comm wrapper (the drop is a small subset of a run), measured, and one row is
appended to ``drops.csv``; the centroid is broadcast so every rank unwraps
the next sample around the same point.  At the end of a run rank 0 logs a
summary (final values and the means over the last quarter of the samples,
against the references of ``reference_D``, ``reference_angle`` and
``reference_velocity`` when given) and plots ``drops.png``.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import log
from .bubbles import TimedSampler, _append, _pyplot, _read, _truncate_after, connected_components


# --------------------------------------------------------------------------- geometry
def unwrap(x: np.ndarray, ref: np.ndarray, lengths, periodic) -> np.ndarray:
    """Copy of x with each periodic coordinate moved to the image nearest ref."""
    x = np.array(x, dtype=np.float64, copy=True)
    for a, per in enumerate(periodic):
        if per:
            L = float(lengths[a])
            d = x[:, a] - ref[a]
            x[:, a] = ref[a] + d - L * np.round(d / L)
    return x


def circular_mean(x: np.ndarray, w: np.ndarray, lo, lengths, periodic) -> np.ndarray:
    """Weighted mean position; along a periodic axis the circular mean (a first
    guess of the centre of a drop that may straddle the boundary)."""
    c = (x * w[:, None]).sum(axis=0) / w.sum()
    for a, per in enumerate(periodic):
        if per:
            L = float(lengths[a])
            th = 2.0 * math.pi * (x[:, a] - lo[a]) / L
            s, co = float((w * np.sin(th)).sum()), float((w * np.cos(th)).sum())
            c[a] = lo[a] + (math.atan2(s, co) % (2.0 * math.pi)) * L / (2.0 * math.pi)
    return c


@dataclass
class DropShape:
    n: int
    volume: float
    centroid: np.ndarray
    velocity: np.ndarray
    axes: np.ndarray  # semi-axes L, B (, W)
    deformation: float
    angle: float  # degrees, major axis against the flow axis, in (-90, 90]
    tensor: np.ndarray


def shape_moments(x: np.ndarray, vol: np.ndarray, mass: np.ndarray, v: np.ndarray | None, dx: float,
                  flow_axis: int = 0, gradient_axis: int = 1) -> DropShape:
    """Shape of one drop from unwrapped particle positions (see the module docstring)."""
    dim = x.shape[1]
    n = x.shape[0]
    if n == 0:
        nan = np.full(dim, np.nan)
        return DropShape(0, 0.0, nan, nan, np.full(dim, np.nan), float("nan"), float("nan"),
                         np.full((dim, dim), np.nan))
    Vt = float(vol.sum())
    c = (x * vol[:, None]).sum(axis=0) / Vt
    u = (v * mass[:, None]).sum(axis=0) / float(mass.sum()) if v is not None else np.zeros(dim)
    d = x - c
    M = (d.T * vol) @ d / Vt + dx * dx / 12.0 * np.eye(dim)
    w, E = np.linalg.eigh(M)
    k = 4.0 if dim == 2 else 5.0
    semi = np.sqrt(k * np.clip(w, 0.0, None))
    if dim == 2:
        iL, iB = 1, 0
        axes = np.array([semi[1], semi[0]])
    else:
        third = [a for a in range(3) if a not in (flow_axis, gradient_axis)][0]
        iW = int(np.argmax(np.abs(E[third, :])))
        rest = [i for i in range(3) if i != iW]
        iL, iB = (rest[1], rest[0]) if semi[rest[1]] >= semi[rest[0]] else (rest[0], rest[1])
        axes = np.array([semi[iL], semi[iB], semi[iW]])
    e = E[:, iL]
    ang = math.degrees(math.atan2(float(e[gradient_axis]), float(e[flow_axis])))
    if ang > 90.0:
        ang -= 180.0
    elif ang <= -90.0:
        ang += 180.0
    L, B = float(semi[iL]), float(semi[iB])
    D = (L - B) / (L + B) if L + B > 0 else float("nan")
    if not D > 1e-9:  # round (a lattice sphere): no major axis
        ang = float("nan")
    return DropShape(n, Vt, c, u, axes, D, ang, M)


def axial_extent(x: np.ndarray, centroid: np.ndarray, dx: float, flow_axis: int = 0) -> tuple[float, float]:
    """(front, rear): the distances along +flow_axis / -flow_axis from the centroid to
    the drop's surface on the line through the centroid, from unwrapped positions.

    The tips are the outermost particles within dx of that line, plus dx / 2 (half
    a lattice cell: a lattice fill of a sphere of radius R then gives R within
    dx / 2).  NaN when no particle lies near the line (a drop with a hole on
    its axis, or an empty set)."""
    if x.shape[0] == 0:
        return float("nan"), float("nan")
    d = x - centroid
    across = np.delete(d, flow_axis, axis=1)
    near = (across ** 2).sum(axis=1) <= dx * dx
    if not near.any():
        return float("nan"), float("nan")
    s = d[near, flow_axis]
    return float(s.max() + 0.5 * dx), float(-s.min() + 0.5 * dx)


def periodic_components(x: np.ndarray, link: float, lo, hi, periodic) -> np.ndarray:
    """Connected components (labels 0..k-1 by smallest index) of points inside
    the box [lo, hi), joined across the periodic faces: points within `link` of
    a periodic face get an image beyond the opposite face, the images are
    linked with everything else and each image's component is merged with its
    original's."""
    x = np.ascontiguousarray(x, dtype=np.float64)
    n, dim = x.shape
    if n == 0:
        return np.zeros(0, dtype=np.int64)
    pts, orig = [x], [np.arange(n)]
    for a in range(dim):
        if not periodic[a]:
            continue
        L = hi[a] - lo[a]
        allp, allo = np.concatenate(pts), np.concatenate(orig)
        add_p, add_o = [], []
        near_lo = allp[:, a] < lo[a] + link
        near_hi = allp[:, a] > hi[a] - link
        for sel, shift in ((near_lo, L), (near_hi, -L)):
            if sel.any():
                p = allp[sel].copy()
                p[:, a] += shift
                add_p.append(p)
                add_o.append(allo[sel])
        pts += add_p
        orig += add_o
    allp, allo = np.concatenate(pts), np.concatenate(orig)
    lab = connected_components(allp, link)
    # merge: the label of each image with the label of its original (union-find on labels)
    parent = np.arange(int(lab.max()) + 1)

    def find(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for a_, b_ in set(zip(lab[n:].tolist(), lab[allo[n:]].tolist())):
        ra, rb = find(a_), find(b_)
        if ra != rb:
            parent[max(ra, rb)] = min(ra, rb)
    roots = np.array([find(i) for i in lab[:n]])
    _, labels = np.unique(roots, return_inverse=True)
    # relabel by each component's smallest index (as connected_components does)
    first = np.full(labels.max() + 1, n)
    np.minimum.at(first, labels, np.arange(n))
    rank = np.argsort(np.argsort(first))
    return rank[labels].astype(np.int64)


# --------------------------------------------------------------------------- references
def taylor(Ca: float, lam: float) -> tuple[float, float]:
    """Taylor's small-Ca deformation and orientation (degrees) of a drop in simple shear (3D)."""
    D = Ca * (19.0 * lam + 16.0) / (16.0 * lam + 16.0)
    th = math.pi / 4.0 - Ca * (2.0 * lam + 3.0) * (19.0 * lam + 16.0) / (80.0 * (1.0 + lam))
    return D, math.degrees(th)


def small_drop_velocity(a_over_H: float, lam: float) -> float:
    """U_d / U_c of a small drop on the centreline of plane Poiseuille flow (H: half gap)."""
    return 1.0 - lam * a_over_H ** 2 / (3.0 * lam + 2.0)


# --------------------------------------------------------------------------- config
def check_config(cfg: dict, ctx) -> None:
    """Cross-key checks of diagnostics.drop (called by schema.physical_checks)."""
    d = cfg["diagnostics"].get("drop")
    if not d or not d["enabled"]:
        return
    path = ("diagnostics", "drop")
    phases = list(cfg["phases"])
    if d["phase"] is None:  # the phase that is not the first fluid block's (the ambient's)
        others = [p for p in phases if p != cfg["fluid"][0]["phase"]]
        if len(others) != 1:
            raise ctx.error(path + ("phase",), "name the drop phase (it cannot be inferred)")
        d["phase"] = others[0]
    elif d["phase"] not in phases:
        raise ctx.error(path + ("phase",), f"unknown phase '{d['phase']}'; defined: {', '.join(phases)}")
    dim = cfg["dim"]
    for k in ("flow_axis", "gradient_axis"):
        if d[k] >= dim:
            raise ctx.error(path + (k,), f"must be < dim = {dim}, got {d[k]}")
    if d["flow_axis"] == d["gradient_axis"]:
        raise ctx.error(path + ("gradient_axis",), "must differ from flow_axis")
    if d["every"] is None:
        d["every"] = cfg["output"]["snapshot_every"] / 10.0
    from ..expressions import evaluate

    for k in ("reference_D", "reference_angle", "reference_velocity"):
        if d[k] is not None:
            try:
                float(evaluate(d[k], np.zeros((1, dim)), cfg["params"])[0])
            except ValueError as e:
                raise ctx.error(path + (k,), str(e)) from None


# --------------------------------------------------------------------------- run-time monitor
class DropMonitor(TimedSampler):
    """Samples the drop of a running simulation (see the module docstring).

    Collective: `maybe_sample`, `sample`, `state_dict` and `finish` are called
    on every rank; rank 0 computes, writes and plots."""

    def __init__(self, cfg: dict, sim, out_dir, restart_state: dict | None = None):
        from ..expressions import evaluate

        d = cfg["diagnostics"]["drop"]
        self.comm = sim.comm
        self.log = log.get("psph.drops")
        m = sim.model
        self.dim = m.dim
        self.dx = m.dx
        self.phase = m.phase_names.index(d["phase"])
        self.diffuse = m.interface == "diffuse"
        self.sign = 1.0 if self.phase == m.liquid else -1.0
        self.flow, self.grad = int(d["flow_axis"]), int(d["gradient_axis"])
        self.link = d["link"] * m.dx
        self.min_particles = d["min_particles"]
        self.every = d["every"]
        self.plot = d["plot"]
        dom = sim.domain
        self.lo = np.asarray(dom.lo, float)
        self.hi = np.asarray(dom.hi, float)
        self.lengths = dom.length
        self.periodic = tuple(bool(p) for p in dom.periodic)
        self.refs = {}
        for k, name in (("reference_D", "D"), ("reference_angle", "angle"), ("reference_velocity", "velocity")):
            if d[k] is not None:
                self.refs[name] = float(evaluate(d[k], np.zeros((1, self.dim)), cfg["params"])[0])
        self.out = Path(out_dir)
        self.path = self.out / "drops.csv"
        axes = "xyz"[: self.dim]
        self.cols = (["step", "t", "n", "volume"] + [f"c{a}" for a in axes] + [f"v{a}" for a in axes]
                     + ["L", "B"] + (["W"] if self.dim == 3 else [])
                     + ["D", "angle", "n_components", "largest_fraction", "front", "rear"])
        self.next_t = cfg["time"]["start"]
        self.centroid = None  # the previous sample's (unwrapped) centroid
        if restart_state:
            self.next_t = float(restart_state["next_t"])
            c = restart_state.get("centroid")
            self.centroid = np.asarray(c, float) if c is not None else None
        if self.comm.rank == 0:
            if restart_state is None:
                self.path.unlink(missing_ok=True)
                (self.out / "drops.png").unlink(missing_ok=True)
            else:
                _truncate_after(self.path, sim.t, sim.step)
                self._keep_old_columns()
        self.last = None

    def _keep_old_columns(self) -> None:
        """A restart continuing a drops.csv begun by an older version, whose header
        lacks the columns added since: go on writing its columns only, so the file
        stays one table."""
        if not self.path.exists():
            return
        with open(self.path) as fh:
            head = fh.readline().strip().split(",")
        if head != self.cols and head == self.cols[:len(head)]:
            self.log.info(f"drops.csv has the older columns {head[-1]!r} last: {', '.join(self.cols[len(head):])} "
                          f"are not written in this run")
            self.cols = head

    # ------------------------------------------------------------------ sampling
    def _local(self, sim):
        P = sim.P
        sel = P.real("kind") == 0
        if P.has("zone"):
            sel &= P.real("zone") == 0
        if self.diffuse:
            sel &= self.sign * P.real("C") > 0.0
        else:
            sel &= P.real("phase") == self.phase
        idx = np.flatnonzero(sel)
        x = P.real("x")[idx].copy()
        sim.domain.wrap(x)  # (between neighbour-list builds positions may stray out of the box)
        return (P.real("gid")[idx].copy(), x, P.real("m")[idx].copy(),
                P.real("rho")[idx].copy(), P.real("v")[idx].copy())

    def measure(self, x, vol, mass, v):
        """(DropShape, n_components, largest volume fraction, (front, rear)) of gathered
        drop particles."""
        if x.shape[0] == 0:
            nan = float("nan")
            return shape_moments(x, vol, mass, v, self.dx, self.flow, self.grad), 0, nan, (nan, nan)
        ref = self.centroid if self.centroid is not None else \
            circular_mean(x, vol, self.lo, self.lengths, self.periodic)
        xu = unwrap(x, ref, self.lengths, self.periodic)
        if self.centroid is None:  # a second pass about the first estimate
            c = (xu * vol[:, None]).sum(axis=0) / vol.sum()
            xu = unwrap(x, c, self.lengths, self.periodic)
        s = shape_moments(xu, vol, mass, v, self.dx, self.flow, self.grad)
        labels = periodic_components(x, self.link, self.lo, self.hi, self.periodic)
        counts = np.bincount(labels)
        vols = np.bincount(labels, weights=vol)
        big = counts >= self.min_particles
        ncomp = int(big.sum())
        frac = float(vols[big].max() / vol.sum()) if ncomp else float("nan")
        return s, ncomp, frac, axial_extent(xu, s.centroid, self.dx, self.flow)

    def sample(self, sim) -> None:
        parts = self.comm.gather(self._local(sim))
        row = None
        if self.comm.rank == 0:
            gid = np.concatenate([p[0] for p in parts])
            order = np.argsort(gid, kind="stable")  # the same order on any rank count
            x = np.concatenate([p[1] for p in parts]).reshape(-1, self.dim)[order]
            mass = np.concatenate([p[2] for p in parts])[order]
            rho = np.concatenate([p[3] for p in parts])[order]
            v = np.concatenate([p[4] for p in parts]).reshape(-1, self.dim)[order]
            s, ncomp, frac, tips = self.measure(x, mass / rho, mass, v)
            row = [sim.step, sim.t, s.n, s.volume, *s.centroid.tolist(), *s.velocity.tolist(),
                   *s.axes.tolist(), s.deformation, s.angle, ncomp, frac, *tips]
            _append(self.path, self.cols, [row[:len(self.cols)]])
            self.last = s
        c = self.comm.bcast(None if row is None else row[4:4 + self.dim])
        if c is not None and all(np.isfinite(c)):
            self.centroid = np.asarray(c, float)

    # ------------------------------------------------------------------ state and summary
    def state_dict(self) -> dict:
        return {"next_t": self.next_t, "centroid": None if self.centroid is None else self.centroid.tolist()}

    def summary(self) -> dict:
        """Final values and means over the last quarter of the sampled time (rank 0)."""
        if not self.path.exists():
            return {}
        rows = _read(self.path)
        if not rows:
            return {}
        t = rows["t"]
        late = t >= t[0] + 0.75 * (t[-1] - t[0])
        fa = "xyz"[self.flow]
        out = {"t": float(t[-1]), "samples": int(t.size), "flow_axis": fa}
        for name, col in (("D", "D"), ("angle", "angle"), ("velocity", f"v{fa}"),
                          ("n_components", "n_components"), ("volume", "volume"),
                          ("front", "front"), ("rear", "rear")):
            if col not in rows:  # (a drops.csv begun by an older version)
                continue
            out[name] = float(rows[col][-1])
            vals = rows[col][late]
            # (all NaN: the angle of a drop still round, tips of a drop with a hole on its axis)
            ok = np.isfinite(vals)
            out[name + "_late_mean"] = float(vals[ok].mean()) if ok.any() else float("nan")
            # the window's spread says whether the drop has settled (a mean of a shape still
            # wandering is not a steady value: the 3D shear drop at N = 10 wanders by +-3 % in D)
            out[name + "_late_min"] = float(vals[ok].min()) if ok.any() else float("nan")
            out[name + "_late_max"] = float(vals[ok].max()) if ok.any() else float("nan")
        out["late_from"] = float(t[late][0])
        out["references"] = dict(self.refs)
        return out

    def finish(self) -> None:
        if self.comm.rank != 0:
            return
        s = self.summary()
        if not s:
            self.log.info("drop: no sample")
            return
        # machine-readable copy for `python -m psph compare` and scripts
        (self.out / "drop_summary.json").write_text(json.dumps(s, indent=1, default=float) + "\n")
        fa = "xyz"[self.flow]
        self.log.info(f"drop at t = {s['t']:.6g} s ({s['samples']} samples; means over t >= {s['late_from']:.4g} s "
                      f"in brackets): D = {s['D']:.4g} ({s['D_late_mean']:.4g}), angle = {s['angle']:.3g} deg "
                      f"({s['angle_late_mean']:.3g}), velocity v{fa} = {s['velocity']:.4g} m/s "
                      f"({s['velocity_late_mean']:.4g}), components {int(s['n_components'])}")
        for name, unit in (("D", ""), ("angle", " deg"), ("velocity", " m/s")):
            if name in s["references"]:
                ref = s["references"][name]
                val = s[name + "_late_mean"]
                lo, hi = s.get(name + "_late_min", math.nan), s.get(name + "_late_max", math.nan)

                def rel(v, ref=ref):
                    return 100 * (v - ref) / ref if ref else float("nan")

                self.log.info(f"drop {name}: {val:.4g}{unit} (late mean; {lo:.4g} to {hi:.4g}) against the "
                              f"reference {ref:.4g}{unit}: {rel(val):+.1f} % ({rel(lo):+.1f} to {rel(hi):+.1f} %)")
        if self.plot:
            self.plot_series()

    # ------------------------------------------------------------------ plot
    def plot_series(self) -> Path | None:
        plt = _pyplot(self.log)
        if plt is None or not self.path.exists():
            return None
        rows = _read(self.path)
        if not rows:
            return None
        t = rows["t"]
        fa = "xyz"[self.flow]
        tips = "front" in rows
        fig, ax = plt.subplots(4 if tips else 3, 1, figsize=(7, 10.5 if tips else 8), sharex=True)
        for a_, col, lab, ref in ((ax[0], "D", "D = (L - B)/(L + B)", "D"),
                                  (ax[1], "angle", "angle [deg]", "angle"),
                                  (ax[2], f"v{fa}", f"drop velocity v{fa} [m/s]", "velocity")):
            a_.plot(t, rows[col], lw=1.0)
            if ref in self.refs:
                a_.axhline(self.refs[ref], ls=":", color="k", lw=0.8)
                a_.text(t[0], self.refs[ref], " reference", va="bottom", fontsize=7)
            a_.set_ylabel(lab)
        if tips:
            ax[3].plot(t, rows["front"], lw=1.0, label="front (ahead of the centroid)")
            ax[3].plot(t, rows["rear"], lw=1.0, label="rear")
            ax[3].set_ylabel(f"tip distance along {fa} [m]")
            ax[3].legend(fontsize=7)
        ax[-1].set_xlabel("t [s]")
        nc = rows["n_components"]
        ax[0].set_title(f"drop: {int(nc[-1])} component(s) at the end" if len(nc) else "drop")
        fig.tight_layout()
        path = self.out / "drops.png"
        fig.savefig(path, dpi=120)
        plt.close(fig)
        return path
