"""Build the particle set of a scene from its validated config.

The scene is a fluid box (`domain`) lined, on chosen faces, with layers of
wall particles *outside* the box, plus optional solid bodies whose surface
layers become wall particles.  Every particle sits on one Cartesian lattice
lo + (i + 1/2) dx, so walls and fluid interlock without gaps.

Global ids follow the generation order (fluid blocks in order, then walls),
which does not depend on the rank count.  Every rank generates the lattice
and keeps the particles of its slab (replicated generation: simple and
deterministic; a per-slab generator is the upgrade path for very large 3D
runs).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import open_boundaries
from .domain import Domain
from .expressions import evaluate
from .geometry import build_shape, lattice
from .model import Model
from .state import FLUID, VECTOR, WALL, FieldSpec, Particles

# Fields of the single-phase WCSPH core beyond the core set.
CORE_EXTRA = (
    FieldSpec("vol", np.dtype(np.float64), 0, "m^3", "particle volume (1/number density; m/rho for walls)"),
    FieldSpec("vwall", np.dtype(np.float64), VECTOR, "m/s", "prescribed wall velocity (walls only)"),
    FieldSpec("vv", np.dtype(np.float64), VECTOR, "m/s", "velocity seen by the viscous term (walls: extrapolated)"),
    FieldSpec("slip", np.dtype(np.int8), 0, "", "walls: 1 free slip, 0 no slip"),
)

# Fields of the sharp-interface surface tension (interface.model: csf) only.
INTERFACE_FIELDS = (
    FieldSpec("C", np.dtype(np.float64), 0, "", "colour: 1 in interface.liquid, 0 in the other phase"),
    FieldSpec("cn", np.dtype(np.float64), VECTOR, "1/m", "colour gradient (interface normal, psph/physics/csf.py)"),
)


# Field of the smoothed normal direction (interface.normal_smoothing, csf stress form) only.
SMOOTHED_NORMAL_FIELDS = (
    FieldSpec("cs", np.dtype(np.float64), VECTOR, "1/m",
              "colour gradient with the layer's mean direction (psph/physics/csf.py, Eq. 2')"),
)


# Field of the second width's colour gradient (interface.curvature_widths, csf curvature form) only.
WIDE_NORMAL_FIELDS = (
    FieldSpec("cn2", np.dtype(np.float64), VECTOR, "1/m",
              "colour gradient at the wider of the two curvature widths (psph/physics/csf.py, Eq. 5w)"),
)


# Field of the smoothed colour (interface.colour_smoothing, csf) only.
SMOOTHED_COLOUR_FIELDS = (
    FieldSpec("cc", np.dtype(np.float64), 0, "", "Shepard-smoothed colour whose gradient is the normal "
                                                "(psph/physics/csf.py, Eq. 1s)"),
)


# Fields of the diffuse interface (interface.model: diffuse) only.
DIFFUSE_FIELDS = (
    FieldSpec("C", np.dtype(np.float64), 0, "", "order parameter: +1 interface.liquid, -1 the other phase "
                                                "(Cahn-Hilliard, psph/physics/diffuse.py)"),
    FieldSpec("gC", np.dtype(np.float64), VECTOR, "1/m", "gradient of the order parameter"),
    FieldSpec("phi", np.dtype(np.float64), 0, "Pa", "chemical potential (Eq. 14-15)"),
)


# Field of the transport-velocity formulation (eos.transport_velocity) only.
TRANSPORT_FIELDS = (
    FieldSpec("dvt", np.dtype(np.float64), VECTOR, "m/s",
              "transport-velocity offset v~ - v = dt/2 a_b (psph/physics/transport.py)"),
)


# Field of the full viscous form (viscosity.form full, or auto at a viscosity ratio) only.
VISCOUS_FULL_FIELDS = (
    FieldSpec("kv", np.dtype(np.float64), 0, "",
              "full viscous form: the particle's kernel-moment factor (~ d + 2, psph/physics/momentum.py)"),
)


# Every optional field above: the names output.fields may take (a scene has the ones its
# model needs, model_fields).
OPTIONAL_FIELDS = (INTERFACE_FIELDS + SMOOTHED_NORMAL_FIELDS + SMOOTHED_COLOUR_FIELDS + WIDE_NORMAL_FIELDS
                   + DIFFUSE_FIELDS + TRANSPORT_FIELDS + VISCOUS_FULL_FIELDS)


def model_fields(model: Model) -> tuple:
    """Fields the scene's optional terms need beyond the core ones."""
    extra = TRANSPORT_FIELDS if model.p_transport > 0.0 else ()
    if model.viscous_full_factor > 0.0:
        extra = extra + VISCOUS_FULL_FIELDS
    if model.interface == "csf":
        return (INTERFACE_FIELDS + (SMOOTHED_NORMAL_FIELDS if model.normal_smoothing else ())
                + (SMOOTHED_COLOUR_FIELDS if model.colour_smoothing > 0 else ())
                + (WIDE_NORMAL_FIELDS if model.curvature_h else ()) + extra)
    if model.interface == "diffuse":
        return DIFFUSE_FIELDS + extra
    return extra


def initial_colour(model: Model, phase: np.ndarray) -> np.ndarray:
    """Sharp initial colour from the phase: csf 1 / 0, diffuse +1 / -1."""
    liquid = (phase == model.liquid).astype(np.float64)
    return 2.0 * liquid - 1.0 if model.interface == "diffuse" else liquid


@dataclass
class SceneParticles:
    """The generated particle set (all ranks' particles, before decomposition)."""

    data: dict  # field name -> array
    count: int
    domain: Domain  # the computational box (fluid box + wall layers)
    fluid_box: tuple  # (lo, hi) of the fluid box
    n_fluid: int
    n_wall: int
    open_faces: list  # non-periodic faces without a wall (outflow: particles removed)


def wall_layers(model: Model, requested: int) -> int:
    """Layers needed so a fluid particle at the wall sees a full kernel support."""
    auto = int(math.ceil(model.support / model.dx - 1e-9))
    return requested if requested > 0 else auto


def generate(cfg: dict, model: Model) -> SceneParticles:
    dim = cfg["dim"]
    dx = model.dx
    params = model.params
    lo = np.asarray(cfg["domain"]["lo"], float)
    hi = np.asarray(cfg["domain"]["hi"], float)
    periodic = list(cfg["domain"]["periodic"])

    # Extend the box by the wall layers on faces that carry walls.
    ext_lo, ext_hi = lo.copy(), hi.copy()
    face_layers = {}
    for w in cfg["walls"]:
        nl = wall_layers(model, w["layers"])
        for f in w["faces"]:
            face_layers[f] = max(face_layers.get(f, 0), nl)
    for f, nl in face_layers.items():
        a = "xyz".index(f[0])
        if f[1] == "-":
            ext_lo[a] = lo[a] - nl * dx
        else:
            ext_hi[a] = hi[a] + nl * dx
    solid_shapes = [build_shape(w["shape"], dim) for w in cfg["walls"] if w["shape"] is not None]
    solid_nl = max([wall_layers(model, w["layers"]) for w in cfg["walls"] if w["shape"] is not None], default=0)

    pts = lattice(ext_lo, ext_hi, dx)
    inside = np.all((pts >= lo) & (pts <= hi), axis=1)
    in_solid = np.zeros(len(pts), dtype=bool)
    for s in solid_shapes:
        in_solid |= s.contains(pts)

    # ---- fluid blocks, in order; a point belongs to the first block containing it
    free = inside & ~in_solid
    # Inflow buffers (psph/open_boundaries.py) take their lattice points before
    # every fluid block and are filled after them, as extra blocks.
    buffers = open_boundaries.buffer_blocks(cfg, model, pts, free) if cfg.get("inflow") else []
    for buf in buffers:
        free &= ~buf["mask"]
    blocks = list(cfg["fluid"]) + buffers
    fluid_idx, fluid_phase, fluid_block = [], [], []
    for b, blk in enumerate(blocks):
        shape = build_shape(blk["shape"], dim)
        sel = blk["mask"] if "mask" in blk else free & shape.contains(pts)
        idx = np.flatnonzero(sel)
        free[idx] = False
        fluid_idx.append(idx)
        fluid_phase.append(np.full(idx.size, model.phase_names.index(blk["phase"]), dtype=np.int8))
        fluid_block.append(np.full(idx.size, b, dtype=np.int32))
    fidx = np.concatenate(fluid_idx) if fluid_idx else np.zeros(0, np.int64)
    fphase = np.concatenate(fluid_phase) if fluid_phase else np.zeros(0, np.int8)
    fblock = np.concatenate(fluid_block) if fluid_block else np.zeros(0, np.int32)
    xf = pts[fidx]

    # ---- wall particles on faces: outside the box, only beyond wall faces
    widx, wvel, wslip = [], [], []
    taken = np.zeros(len(pts), dtype=bool)
    for w in cfg["walls"]:
        if not w["faces"]:
            continue
        nl = wall_layers(model, w["layers"])
        sel = ~inside & ~taken
        # a point outside the box belongs to this wall if, along every axis on
        # which it is outside, it lies beyond one of this wall's faces within nl layers
        ok = np.ones(len(pts), dtype=bool)
        beyond_any = np.zeros(len(pts), dtype=bool)
        for a in range(dim):
            below = pts[:, a] < lo[a]
            above = pts[:, a] > hi[a]
            f_lo, f_hi = "xyz"[a] + "-", "xyz"[a] + "+"
            allowed_below = f_lo in w["faces"] or f_lo in face_layers
            allowed_above = f_hi in w["faces"] or f_hi in face_layers
            ok &= ~below | allowed_below
            ok &= ~above | allowed_above
            mine = (below & (f_lo in w["faces"]) & (pts[:, a] > lo[a] - nl * dx)) | (
                above & (f_hi in w["faces"]) & (pts[:, a] < hi[a] + nl * dx)
            )
            beyond_any |= mine
        sel &= ok & beyond_any
        idx = np.flatnonzero(sel)
        taken[idx] = True
        widx.append(idx)
        wvel.append(np.tile(np.asarray(w["velocity"], float), (idx.size, 1)))
        wslip.append(np.full(idx.size, 1 if w["slip"] == "free_slip" else 0, dtype=np.int8))
    # ---- solid bodies: lattice points inside the body within nl layers of fluid
    for w in cfg["walls"]:
        if w["shape"] is None:
            continue
        shape = build_shape(w["shape"], dim)
        cand = np.flatnonzero(shape.contains(pts) & ~taken)
        if cand.size and xf.shape[0]:
            keep = _near(pts[cand], xf, wall_layers(model, w["layers"]) * dx + 1e-9 * dx)
            cand = cand[keep]
        else:
            cand = cand[:0]
        taken[cand] = True
        widx.append(cand)
        wvel.append(np.tile(np.asarray(w["velocity"], float), (cand.size, 1)))
        wslip.append(np.full(cand.size, 1 if w["slip"] == "free_slip" else 0, dtype=np.int8))
    del solid_nl
    widx_all = np.concatenate(widx) if widx else np.zeros(0, np.int64)
    xw = pts[widx_all]
    nf, nw = xf.shape[0], xw.shape[0]
    n = nf + nw

    # ---- fields
    data = {}
    data["gid"] = np.arange(n, dtype=np.int64)
    data["x"] = np.concatenate([xf, xw]).reshape(n, dim)
    v = np.zeros((n, dim))
    p = np.zeros(n)
    for b, blk in enumerate(blocks):
        sel = np.flatnonzero(fblock == b)
        if sel.size == 0:
            continue
        if blk["velocity"] is not None:
            for a in range(dim):
                v[sel, a] = evaluate(blk["velocity"][a], xf[sel], params)
        if blk["pressure"] is not None:
            p[sel] = evaluate(blk["pressure"], xf[sel], params)
    vwall = np.zeros((n, dim))
    if nw:
        vwall[nf:] = np.concatenate(wvel)
        v[nf:] = vwall[nf:]
    data["v"] = v
    data["vwall"] = vwall
    data["vv"] = v.copy()
    data["kind"] = np.concatenate([np.full(nf, FLUID), np.full(nw, WALL)]).astype(np.int8)
    # Walls take the phase of the first fluid block (the ambient liquid).
    wall_phase = model.phase_names.index(cfg["fluid"][0]["phase"])
    phase = np.concatenate([fphase, np.full(nw, wall_phase, dtype=np.int8)])
    data["phase"] = phase
    if model.interface != "none":
        # Walls carry the ambient phase's colour; csf leaves them out of its sums anyway,
        # diffuse overwrites it every step with the wetting colour (diffuse.wall_colour).
        data["C"] = initial_colour(model, phase)
    data["slip"] = np.concatenate([np.zeros(nf, np.int8)] + ([np.concatenate(wslip)] if nw else []))
    rho0 = model.rho0[phase]
    # Initial density from the initial pressure through the inverse EOS.
    # `pressure` is the gauge pressure above the background pressure.
    ratio = 1.0 + p / model.B
    if np.any(ratio <= 0):
        raise ValueError("initial pressure below -B: the EOS has no density for it")
    rho = rho0 * ratio ** (1.0 / model.gamma)
    rho[nf:] = rho0[nf:]
    data["rho"] = rho
    data["p"] = p + model.p_background
    vol = np.full(n, dx ** dim)
    data["m"] = rho * vol
    data["vol"] = vol
    if open_boundaries.enabled(cfg):
        data["zone"] = open_boundaries.scene_zones(cfg, fblock, nw)

    dom = Domain(tuple(ext_lo), tuple(ext_hi), tuple(bool(q) for q in periodic))
    open_faces = [
        f"{'xyz'[a]}{s}" for a in range(dim) for s in "-+"
        if not periodic[a] and f"{'xyz'[a]}{s}" not in face_layers
    ]
    return SceneParticles(data, n, dom, (lo, hi), nf, nw, open_faces)


def _near(cand: np.ndarray, others: np.ndarray, radius: float) -> np.ndarray:
    """Mask of `cand` points that have a point of `others` within `radius`."""
    from .kernels.neighbours import build_neighbour_list

    allp = np.ascontiguousarray(np.concatenate([cand, others]))
    offsets, nbr = build_neighbour_list(allp, cand.shape[0], allp.shape[0], radius)
    keep = np.zeros(cand.shape[0], dtype=bool)
    counts = np.diff(offsets)
    rows = np.repeat(np.arange(cand.shape[0]), counts)
    keep[np.unique(rows[nbr >= cand.shape[0]])] = True
    return keep


def make_particles(dim: int, extra=()) -> Particles:
    from .state import CORE_FIELDS

    return Particles(dim, fields=CORE_FIELDS + CORE_EXTRA + tuple(extra))


def load_into(particles: Particles, scene: SceneParticles, index: np.ndarray) -> None:
    """Put the selected scene particles into `particles` as real particles."""
    particles.add_real({k: v[index] for k, v in scene.data.items()}, int(index.size))
