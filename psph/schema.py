"""The configuration schema: every key, its type, unit, default and meaning.

`docs/config_reference.yaml` is generated from this file.  Physical checks
that involve several keys (spacing against the domain, walls on periodic
faces, phases that exist) live in `physical_checks`.
"""
from __future__ import annotations

import numpy as np

from .config import Key, ListOf, MapOf, Section
from .geometry import ShapeError, build_shape

FACES = ("x-", "x+", "y-", "y+", "z-", "z+")

PHASE = Section(
    {
        "rho0": Key("float", unit="kg/m^3", gt=0, doc="reference density"),
        "mu": Key("float", unit="Pa s", min=0, doc="dynamic viscosity"),
    },
    doc="one fluid phase",
)

FLUID_BLOCK = Section(
    {
        "shape": Key("any", doc="region filled with particles: {box|sphere|circle|cylinder|union|difference|intersection|all: ...}"),
        "phase": Key("str", doc="name of a phase in 'phases'"),
        "velocity": Key("vector", default=None, nullable=True, length="dim", item=Key("expr"), unit="m/s",
                        doc="initial velocity per component: numbers or expressions in x, y, z, r and params"),
        "pressure": Key("expr", default=None, nullable=True, unit="Pa",
                        doc="initial pressure (number or expression); density follows from the EOS"),
    },
    doc="a fluid region",
)

WALL_BLOCK = Section(
    {
        "faces": Key("list", default=[], item=Key("choice", choices=FACES), doc="domain faces lined with wall particles"),
        "shape": Key("any", default=None, nullable=True, doc="a solid body (shape) whose surface layers become wall particles"),
        "layers": Key("int", default=0, min=0, doc="layers of wall particles; 0: enough to cover the kernel support"),
        "velocity": Key("vector", default=None, nullable=True, length="dim", unit="m/s",
                        doc="prescribed wall velocity (tangential along a periodic axis for moving walls)"),
        "slip": Key("choice", default="no_slip", choices=("no_slip", "free_slip"), doc="velocity condition"),
    },
    doc="a wall",
)

SCHEMA = Section(
    {
        "name": Key("str", default="psph-run", doc="run name, used for the default output folder"),
        "dim": Key("int", choices=(2, 3), doc="number of space dimensions (2 or 3)"),
        "params": Key("any", default={}, doc="user constants usable in expressions (a mapping name -> number)"),
        "domain": Section(
            {
                "lo": Key("vector", length="dim", unit="m", doc="lower corner of the fluid box"),
                "hi": Key("vector", length="dim", unit="m", doc="upper corner of the fluid box"),
                "periodic": Key("vector", default=None, nullable=True, length="dim", item=Key("bool"),
                                doc="periodic flag per axis (default: none periodic)"),
            },
            doc="the box; wall layers are added outside it",
            optional=False,
        ),
        "resolution": Section(
            {
                "dx": Key("float", unit="m", gt=0, doc="initial particle spacing"),
                "h_factor": Key("float", default=1.3, gt=0, doc="smoothing length h = h_factor * dx"),
                "kernel": Key("choice", default="cubic_spline", choices=("cubic_spline", "wendland_c2"),
                              doc="smoothing kernel (support 2h); see docs/model.md for the accuracy of each h_factor"),
            },
            doc="spatial resolution",
            optional=False,
        ),
        "phases": MapOf(PHASE, doc="fluid phases by name", min_items=1),
        "eos": Section(
            {
                "gamma": Key("float", default=7.0, gt=0, doc="exponent of the Tait EOS (Eq. 9)"),
                "sound_speed": Key("float", default=None, nullable=True, unit="m/s", gt=0,
                                   doc="artificial sound speed of the densest phase; null: velocity_scale / mach"),
                "velocity_scale": Key("float", default=None, nullable=True, unit="m/s", gt=0,
                                      doc="the scene's velocity scale U, used when sound_speed is null"),
                "mach": Key("float", default=0.1, gt=0, max=1, doc="target Mach number U / c0"),
                "background_pressure": Key("float", default=0.0, unit="Pa", doc="added to the EOS pressure"),
            },
            doc="weakly compressible equation of state p = B((rho/rho0)^gamma - 1) + p_b; one B for all phases",
        ),
        "density": Section(
            {
                "method": Key("choice", default="summation", choices=("summation", "continuity"),
                              doc="summation: rho_i = m_i sum_j W_ij (number density, Hu & Adams 2006); "
                                  "continuity: d rho/dt from the velocity divergence (free surfaces)"),
                "diffusion": Key("float", default=0.1, min=0, max=1,
                                 doc="delta of the delta-SPH density diffusion (continuity only; "
                                     "Fourtakas et al. 2019 hydrostatic form); 0: off"),
            },
            doc="density evaluation",
        ),
        "viscosity": Section(
            {
                "artificial_alpha": Key("float", default=0.0, min=0, doc="Monaghan artificial viscosity alpha (Eq. 7); 0: off"),
            },
            doc="viscous stress: physical (Morris 1997 form) always, artificial optional",
        ),
        "interface": Section(
            {
                "model": Key("choice", default="none", choices=("none", "csf"),
                             doc="surface tension between two phases; csf: sharp interface, colour = phase "
                                 "(basic SPH, Eq. 12-13, Morris 2000); none: nothing of it is built"),
                "sigma": Key("float", default=0.0, min=0, unit="N/m", doc="surface tension coefficient"),
                "liquid": Key("str", default=None, nullable=True,
                              doc="the phase of colour 1 (the other phase has colour 0)"),
                "form": Key("choice", default="stress", choices=("stress", "curvature"),
                            doc="stress: divergence of the capillary stress (momentum-conserving, Hu & Adams "
                                "2006); curvature: sigma kappa grad C (CSF, Adami et al. 2010 curvature)"),
            },
            doc="two-phase surface tension (psph/physics/csf.py)",
        ),
        "body_force": Key("vector", default=None, nullable=True, length="dim", unit="m/s^2",
                          doc="body force per unit mass, gravity included (default 0)"),
        "fluid": ListOf(FLUID_BLOCK, doc="fluid regions, filled on the lattice in order (a later block does not overwrite)", min_items=1),
        "walls": ListOf(WALL_BLOCK, doc="walls (dummy particles, Adami, Hu & Adams 2012)"),
        "wall_repulsion": Section(
            {
                "enabled": Key("bool", default=False, doc="Lennard-Jones repulsion from wall particles (Eq. 10)"),
                "strength": Key("float", default=None, nullable=True, unit="m^2/s^2", gt=0,
                                doc="D of Eq. 10; null: 15 |g| dx as in the paper (or 15 c0^2 dx / L without gravity)"),
            },
            doc="optional extra wall force",
        ),
        "shifting": Section(
            {
                "enabled": Key("bool", default=False,
                               doc="Fickian particle shifting after every step (Lind et al. 2012; Sun et al. 2017 "
                                   "delta+-SPH), with the Taylor correction of v (and of rho when carried); "
                                   "see psph/physics/shifting.py"),
                "coefficient": Key("float", default=6.0, gt=0,
                                   doc="A in delta r = -A h U dt grad C (Lind et al.: A in [1, 6]; Sun et al.'s "
                                       "CFL Ma (2h)^2 is A = 4; 6 is the Taylor-Green-validated value)"),
                "max_shift": Key("float", default=0.1, gt=0, unit="dx",
                                 doc="cap on |delta r| per step, in units of the particle spacing dx"),
                "velocity_scale": Key("float", default=None, nullable=True, unit="m/s", gt=0,
                                      doc="U in the shifting coefficient; null: the current maximum fluid speed"),
                "surface_threshold": Key("float", default=0.95, min=0, max=1,
                                         doc="fluid particles whose Shepard sum sum_j V_j W_ij is below this are "
                                             "taken as near a free surface and shifted tangentially only "
                                             "(1 inside the fluid, ~0.5 on the surface); walls count as support"),
            },
            doc="particle regularisation (off by default; for free-surface scenes check surface_threshold)",
        ),
        "time": Section(
            {
                "start": Key("float", default=0.0, unit="s", doc="start time"),
                "end": Key("float", unit="s", doc="end time"),
                "cfl": Key("float", default=0.25, gt=0, max=1, doc="acoustic factor: dt <= cfl h / (c + |v|) (Eq. 11)"),
                "viscous_factor": Key("float", default=0.125, gt=0, max=1, doc="dt <= f h^2 / nu"),
                "force_factor": Key("float", default=0.25, gt=0, max=1, doc="dt <= f sqrt(h / |a|)"),
                "dt_max": Key("float", default=None, nullable=True, unit="s", gt=0, doc="upper bound on dt"),
                "max_steps": Key("int", default=None, nullable=True, min=0, doc="stop after this many steps (whole run)"),
            },
            doc="time stepping (explicit midpoint predictor-corrector)",
            optional=False,
        ),
        "output": Section(
            {
                "dir": Key("str", default=None, nullable=True, doc="output folder; null: runs/<name>"),
                "snapshot_every": Key("float", default=None, nullable=True, unit="s", gt=0,
                                      doc="simulated time between snapshots; null: (end - start) / 10"),
                "fields": Key("list", default=["gid", "x", "v", "rho", "p", "kind", "phase"], item=Key("str"),
                              doc="fields written to snapshots"),
                "log_every": Key("int", default=0, min=0, doc="steps between plain log lines; 0: about 20 per run"),
                "checkpoint_every_steps": Key("int", default=0, min=0, doc="steps between checkpoints; 0: only at the end"),
                "checkpoint_every_seconds": Key("float", default=3600.0, gt=0, unit="s", doc="wall-clock seconds between checkpoints"),
                "keep_checkpoints": Key("int", default=3, min=1, doc="how many checkpoints to keep"),
            },
            doc="snapshots, checkpoints and logs",
        ),
        "parallel": Section(
            {
                "axis": Key("int", default=None, nullable=True, min=0, max=2, doc="slab axis; null: the longest"),
                "rebalance_every": Key("int", default=200, min=0, doc="steps between balance checks; 0: never"),
                "imbalance_threshold": Key("float", default=1.1, min=1, doc="rebalance when max/mean particle count exceeds this"),
                "skin": Key("float", default=0.1, min=0, max=1, doc="neighbour-list skin as a fraction of the kernel support"),
            },
            doc="domain decomposition",
        ),
    }
)


def physical_checks(cfg: dict, ctx) -> None:
    """Cross-key checks: the error names the key that has to change."""
    dim = cfg["dim"]
    dom = cfg["domain"]
    lo, hi = np.array(dom["lo"]), np.array(dom["hi"])
    if dom["periodic"] is None:
        dom["periodic"] = [False] * dim
    for a in range(dim):
        if not hi[a] > lo[a]:
            raise ctx.error(("domain", "hi", a), f"must exceed domain.lo[{a}] = {lo[a]:g}, got {hi[a]:g}")
    dx = cfg["resolution"]["dx"]
    ext = hi - lo
    if dx > ext.min():
        a = int(np.argmin(ext))
        raise ctx.error(("resolution", "dx"), f"spacing {dx:g} m is larger than the domain extent {ext[a]:g} m along axis {a}")
    for a in range(dim):
        n = ext[a] / dx
        if dom["periodic"][a] and abs(n - round(n)) > 1e-6 * max(n, 1):
            raise ctx.error(("resolution", "dx"),
                            f"a periodic axis must hold a whole number of spacings: axis {a} length {ext[a]:g} / dx = {n:.6g}")
    if not isinstance(cfg["params"], dict) or not all(
        isinstance(v, (int, float)) and not isinstance(v, bool) for v in cfg["params"].values()
    ):
        raise ctx.error(("params",), "must be a mapping of names to numbers")
    t = cfg["time"]
    if not t["end"] > t["start"]:
        raise ctx.error(("time", "end"), f"end time {t['end']:g} s must be after the start time {t['start']:g} s")
    eos = cfg["eos"]
    if eos["sound_speed"] is None and eos["velocity_scale"] is None:
        raise ctx.error(("eos", "sound_speed"), "give eos.sound_speed or eos.velocity_scale (c0 = U / mach)")
    if cfg["body_force"] is None:
        cfg["body_force"] = [0.0] * dim
    phases = cfg["phases"]
    for i, blk in enumerate(cfg["fluid"]):
        if blk["phase"] not in phases:
            raise ctx.error(("fluid", i, "phase"), f"unknown phase '{blk['phase']}'; defined: {', '.join(phases)}")
        try:
            build_shape(blk["shape"], dim, "shape")
        except ShapeError as e:
            raise ctx.error(("fluid", i) + tuple(e.path.split(".")), str(e)) from None
    for i, w in enumerate(cfg["walls"]):
        if not w["faces"] and w["shape"] is None:
            raise ctx.error(("walls", i, "faces"), "a wall needs 'faces' or a 'shape'")
        for f in w["faces"]:
            a = "xyz".index(f[0])
            if a >= dim:
                raise ctx.error(("walls", i, "faces"), f"face {f} does not exist in {dim}D")
            if dom["periodic"][a]:
                raise ctx.error(("walls", i, "faces"), f"face {f} lies on a periodic axis")
        if w["shape"] is not None:
            try:
                build_shape(w["shape"], dim, "shape")
            except ShapeError as e:
                raise ctx.error(("walls", i) + tuple(e.path.split(".")), str(e)) from None
        if w["velocity"] is None:
            w["velocity"] = [0.0] * dim
    itf = cfg["interface"]
    if itf["model"] != "none":
        if len(phases) != 2:
            raise ctx.error(("interface", "model"),
                            f"'{itf['model']}' needs exactly two phases, 'phases' defines {len(phases)}")
        if itf["liquid"] not in phases:
            raise ctx.error(("interface", "liquid"), f"must name one of the phases ({', '.join(phases)}), "
                                                     f"got {itf['liquid']!r}")
        if not itf["sigma"] > 0.0:
            raise ctx.error(("interface", "sigma"), f"must be > 0 with interface.model '{itf['model']}'")
    ax = cfg["parallel"]["axis"]
    if ax is not None and ax >= dim:
        raise ctx.error(("parallel", "axis"), f"must be < dim = {dim}, got {ax}")
    if cfg["output"]["dir"] is None:
        cfg["output"]["dir"] = f"runs/{cfg['name']}"
    if cfg["output"]["snapshot_every"] is None:
        cfg["output"]["snapshot_every"] = (t["end"] - t["start"]) / 10.0
