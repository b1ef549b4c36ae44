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
        "shape": Key("shape", doc="region filled with particles: {box|sphere|circle|cylinder|union|difference|intersection|all: ...}, "
                                  "or {where: 'expression of x, y, z > 0'} (e.g. a perturbed interface); center, radius, lo "
                                  "and hi of every shape may be expressions of params (radius: 'D/2')"),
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
        "shape": Key("shape", default=None, nullable=True, doc="a solid body (shape) whose surface layers become wall particles"),
        "layers": Key("int", default=0, min=0, doc="layers of wall particles; 0: enough to cover the kernel support"),
        "velocity": Key("vector", default=None, nullable=True, length="dim", unit="m/s",
                        doc="prescribed wall velocity (tangential along a periodic axis for moving walls)"),
        "slip": Key("choice", default="no_slip", choices=("no_slip", "free_slip"), doc="velocity condition"),
    },
    doc="a wall",
)

# ---- open boundaries and bubble diagnostics (psph/open_boundaries.py, psph/diagnostics/bubbles.py)
INFLOW_BLOCK = Section(
    {
        "shape": Key("shape", doc="the buffer: {box: ...} (3D also {cylinder: ...} along the direction axis, finite lo/hi); "
                                "its lattice points are filled with buffer particles before any fluid block; at least "
                                "the kernel support plus one spacing long along the direction"),
        "direction": Key("choice", choices=FACES, doc="flow direction, as the buffer face the particles leave through "
                                                      "(y+: along +y; new layers appear at the opposite face)"),
        "phase": Key("str", doc="phase of the injected particles (a name in 'phases')"),
        "flow_rate": Key("expr", default=None, nullable=True, unit="m^3/s (2D: m^2/s)",
                         doc="volumetric flow rate Q (number or expression of params); speed = Q / (N dx^(dim-1)) "
                             "with N the lattice points of one layer, so the injected particle volume is Q t "
                             "exactly; give flow_rate or velocity"),
        "velocity": Key("expr", default=None, nullable=True, unit="m/s",
                        doc="speed of the buffer along 'direction' (number or expression of params), instead of flow_rate"),
        "pressure": Key("expr", default=0.0, unit="Pa",
                        doc="gauge pressure of the buffer particles (their density is the EOS density of it): the "
                            "pressure the injected fluid meets at the buffer exit, e.g. the hydrostatic head of a pool "
                            "(number or expression of params)"),
        "ramp_time": Key("float", default=0.0, min=0, unit="s",
                         doc="the speed rises smoothly, (1 - cos(pi t / ramp_time)) / 2, from 0 at time.start; "
                             "0: the full speed at once (an impulsive start rings the injected gas acoustically)"),
    },
    doc="an inflow buffer: particles moved rigidly at the prescribed speed; a new layer at the entry whenever the last "
        "one has advanced one spacing (global ids from a counter kept in checkpoints); ordinary fluid past the exit",
)

OUTFLOW_BLOCK = Section(
    {
        "shape": Key("shape", doc="the outlet zone: {box: ...} (3D also {cylinder: ...} along the direction axis); at "
                                "least the kernel support plus one spacing thick along the direction"),
        "direction": Key("choice", choices=FACES, doc="the zone face particles leave through (and are removed at)"),
        "phases": Key("list", default=[], item=Key("str"),
                      doc="phases whose particles join the zone (e.g. the gas of a headspace); []: every phase"),
        "flow_rate": Key("expr", default=None, nullable=True, unit="m^3/s (2D: m^2/s)",
                         doc="volumetric rate withdrawn: speed = Q / the zone's geometric cross-section (number or "
                             "expression of params); give flow_rate or velocity"),
        "velocity": Key("expr", default=None, nullable=True, unit="m/s",
                        doc="speed of the zone along 'direction' (number or expression of params), instead of flow_rate"),
        "pressure": Key("expr", default=0.0, nullable=True, unit="Pa",
                        doc="density.method continuity: the zone particles' density is held at the EOS density of "
                            "this gauge pressure (a pressure reservoir); null: not held; unused with summation"),
        "ramp_time": Key("float", default=0.0, min=0, unit="s",
                         doc="the speed rises smoothly from 0 at time.start over this time (as for inflow)"),
    },
    doc="an outlet zone: fluid particles of the selected phases entering it move with the prescribed velocity "
        "and are removed (mass accounted in mass_out) at its exit face",
)

BUBBLES = Section(
    {
        "enabled": Key("bool", default=False, doc="track bubbles: connected components of gas particles"),
        "phase": Key("str", default=None, nullable=True,
                     doc="the gas phase; null: the phase that is not interface.liquid"),
        "region": Key("shape", default=None, nullable=True,
                      doc="shape: only gas particles inside it count (e.g. the pool above the plate, below the "
                          "headspace); null: the whole domain. Inflow buffer and outlet zone particles never count"),
        "orifice": Key("shape", default=None, nullable=True,
                       doc="shape: a component with a particle inside is the bubble attached to the orifice; null: "
                           "no attached bubble (no detachment detection)"),
        "link": Key("float", default=1.5, gt=0, unit="dx",
                    doc="particles closer than link * dx belong to one component"),
        "min_particles": Key("int", default=3, min=1, doc="components with fewer particles are ignored"),
        "min_detached_fraction": Key("float", default=0.2, min=0.0, max=1.0,
                                     doc="a piece that leaves the attached bubble is a detached bubble only if it "
                                         "holds at least this fraction of the attached bubble's particles; smaller "
                                         "pieces (gas shed by the interface) are counted as shed, not as bubbles"),
        "min_separation_time": Key("float", default=0.0, min=0.0, unit="s",
                                   doc="a detachment counts once the piece has stayed apart from the orifice's "
                                       "gas this long (its time stays that of the first separate sample); one "
                                       "that rejoins sooner is a flicker of the contact, not a pinch-off (0: at "
                                       "once)"),
        "min_detached_volume": Key("float", default=0.0, min=0.0, unit="m^3 (2D: m^2)",
                                   doc="and holds at least this volume: a small bubble pinched off by the start-up "
                                       "transient or a remnant of the neck is counted as shed, not as the first "
                                       "bubble (0: no bound)"),
        "every": Key("float", default=None, nullable=True, gt=0, unit="s",
                     doc="simulated time between samples; null: output.snapshot_every / 10"),
        "plot": Key("bool", default=True,
                    doc="write bubbles.png and a picture of the gas at each detachment (matplotlib; skipped with "
                        "a message when it is missing)"),
    },
    doc="bubble diagnostics (psph/diagnostics/bubbles.py): bubbles.csv, bubble_components.csv, "
        "detachments.csv, PNG plots in the output folder",
)

# ---- drop diagnostics (psph/diagnostics/drops.py)
DROP = Section(
    {
        "enabled": Key("bool", default=False, doc="monitor a drop: volume, centroid, velocity, shape (semi-axes, "
                                                  "Taylor deformation D, orientation), connected components"),
        "phase": Key("str", default=None, nullable=True,
                     doc="the drop phase (interface.model diffuse: the particles whose C has its sign); null: the "
                         "phase that is not the first fluid block's"),
        "every": Key("float", default=None, nullable=True, gt=0, unit="s",
                     doc="simulated time between samples; null: output.snapshot_every / 10"),
        "flow_axis": Key("int", default=0, min=0, max=2, doc="the flow direction (0 x, 1 y, 2 z): the angle is "
                                                             "measured from it"),
        "gradient_axis": Key("int", default=1, min=0, max=2,
                             doc="the velocity-gradient direction: the angle is measured towards it, in the "
                                 "flow-gradient plane"),
        "link": Key("float", default=1.5, gt=0, unit="dx",
                    doc="particles closer than link * dx belong to one component (breakup count)"),
        "min_particles": Key("int", default=3, min=1, doc="components with fewer particles are not counted"),
        "reference_D": Key("expr", default=None, nullable=True,
                           doc="reference deformation for the summary (number or expression of params)"),
        "reference_angle": Key("expr", default=None, nullable=True, unit="deg",
                               doc="reference orientation for the summary (number or expression of params)"),
        "reference_velocity": Key("expr", default=None, nullable=True, unit="m/s",
                                  doc="reference drop velocity along flow_axis for the summary (number or "
                                      "expression of params)"),
        "plot": Key("bool", default=True, doc="write drops.png (matplotlib; skipped with a message when missing)"),
    },
    doc="drop diagnostics (psph/diagnostics/drops.py): drops.csv, drops.png in the output folder",
)


SCHEMA = Section(
    {
        "name": Key("str", default="psph-run", doc="run name, used for the default output folder"),
        "dim": Key("int", choices=(2, 3), doc="number of space dimensions (2 or 3)"),
        "params": Key("any", default={}, doc="user constants usable in expressions (a mapping name -> number, or a "
                                             "string: an expression of the params above it); any numeric key may "
                                             "be given as an expression of params, e.g. mu: \"sigma*Ca/(G*a)\""),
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
                "kernel": Key("choice", default="cubic_spline", choices=("cubic_spline", "wendland_c2", "quintic_spline"),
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
                "background_pressure": Key("float", default=0.0, unit="Pa", doc="added to the EOS pressure "
                                           "(or, with transport_velocity, driving only the particles' advection)"),
                "transport_velocity": Key("bool", default=False,
                                          doc="transport-velocity formulation (Adami, Hu & Adams 2013): the "
                                              "background pressure leaves the EOS (momentum sees the gauge "
                                              "pressure) and only corrects the velocity the particles are moved "
                                              "with; background_pressure 0 then means rho0 c0^2 of the densest "
                                              "phase (Adami et al.'s choice); needs density.method summation"),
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
                "form": Key("choice", default="auto", choices=("auto", "morris", "full"),
                            doc="physical viscous term. morris: Morris et al. 1997, div(mu grad v) (exact for one "
                                "fluid); full: the central-pair form of Espanol & Revenga 2003, div(mu (grad v + "
                                "grad v^T)), which keeps the tangential traction continuous where mu jumps "
                                "(drops with a viscosity ratio); auto: full where the phases' viscosities differ "
                                "and their densities are within a factor 10, morris otherwise (one fluid; "
                                "density ratio 1000: docs/model.md); see psph/physics/momentum.py"),
            },
            doc="viscous stress: physical always (form below), artificial optional",
        ),
        "interface": Section(
            {
                "model": Key("choice", default="none", choices=("none", "csf", "diffuse"),
                             doc="two-phase interface model. csf: sharp interface, colour = phase (basic SPH, "
                                 "Eq. 12-13, Morris 2000); diffuse: Cahn-Hilliard order parameter C in [-1, 1] "
                                 "(DI-SPH, Eq. 14-25); none: nothing of either is built"),
                "sigma": Key("float", default=0.0, min=0, unit="N/m", doc="surface tension coefficient"),
                "liquid": Key("str", default=None, nullable=True,
                              doc="the phase of colour 1 (csf: the other phase has colour 0; diffuse: C = -1)"),
                "form": Key("choice", default="stress", choices=("stress", "curvature", "potential"),
                            per=("csf", "diffuse"),
                            doc="capillary force; a mapping ({csf: curvature, diffuse: stress}) gives each model "
                                "its own, so that one scene file runs with either (a model it omits: stress). "
                                "stress: divergence of the capillary stress, momentum-conserving "
                                "(csf: Hu & Adams 2006; diffuse: Korteweg stress kappa grad C grad C); "
                                "curvature (csf only): sigma kappa grad C (CSF, Adami et al. 2010 curvature); "
                                "potential (diffuse only): -C grad phi, paper Eq. 18 (a body force: not momentum-conserving, but zero at "
                                "the discrete equilibrium; the physical pressure is then p + C phi)"),
                "width": Key("float", default=None, nullable=True, unit="m", gt=0,
                             doc="diffuse: interface width eps (profile tanh(x / (sqrt 2 eps)), C in [-0.9, 0.9] "
                                 "over 4.16 eps); null: the smoothing length h (the kernel must resolve the profile)"),
                "mobility": Key("float", default=None, nullable=True, unit="m^4/(N s)", gt=0,
                                doc="diffuse: Cahn-Hilliard mobility M (dC/dt = M lap phi); null: chosen by "
                                    "mobility_rule (logged; docs/model.md)"),
                "mobility_rule": Key("choice", default="acoustic", choices=("acoustic", "capillary"),
                                     doc="diffuse, mobility null: acoustic: the largest M whose explicit "
                                         "Cahn-Hilliard limit does not bind below the acoustic one; capillary: the "
                                         "profile's relaxation time eps^2/(M beta) set to the capillary time "
                                         "sqrt(rho eps^3/sigma), or the acoustic M if larger (better drop "
                                         "oscillations, worse coarse square/viscous drops: docs/validation.md)"),
                "laplacian": Key("choice", default="brookshaw", choices=("brookshaw", "second_derivative"),
                                 doc="diffuse: SPH Laplacian of C and phi. brookshaw: first-derivative form "
                                     "(Brookshaw 1985 / Morris 1997); second_derivative: kernel Laplacian W'' + "
                                     "(d-1) W'/r, the paper's Eq. 15/17"),
                "contact_angle": Key("float", default=None, nullable=True, min=0, max=180, unit="deg",
                                     doc="static contact angle at walls, measured through the liquid (the phase "
                                         "of colour 1). diffuse: the wetting condition, Eq. 23, k_w = cos theta "
                                         "(null: 90); csf: the normal of the fluid particles next to a wall "
                                         "turned to this angle (psph/physics/csf.py (1w), Brackbill et al. 1992), and the stress "
                                         "form's sum closed at walls with the fluid particle's own stress; null: no "
                                         "condition, the walls left out of the colour gradient and the stress sum"),
                "artificial_stress": Key("float", default=0.0, min=0,
                                         doc="stress forms: Monaghan's artificial stress coefficient epsilon (0: off; "
                                             "0.3 is Monaghan's value): a short-range repulsion f^4 between close "
                                             "particles, isotropic, of epsilon times the tensile part of the total "
                                             "stress (the interface's tangential tension above the pressure, or a "
                                             "negative pressure), so that a background pressure below the "
                                             "interface's tension does not let the interface particles clump "
                                             "(docs/model.md)"),
                "normal_smoothing": Key("bool", default=False,
                                        doc="csf stress form: take the capillary stress's direction from the "
                                            "kernel average of the interface layer's colour gradients (one more "
                                            "pair pass and halo refresh): the raw gradient's direction scatters "
                                            "by 7-9 degrees on a lattice, which makes the tension 3-4 % weak "
                                            "(docs/model.md)"),
                "curvature_divergence": Key("choice", default="tangential", choices=("tangential", "adami"),
                                            doc="csf curvature form (ignored otherwise): the curvature's "
                                                "discrete divergence of the unit normal. tangential: the "
                                                "neighbours' separations projected on the particle's tangent "
                                                "plane, (d-1) in the numerator, exact for a sphere whatever "
                                                "the width of the layer of reliable normals; adami: Adami, Hu "
                                                "& Adams 2010's reproducing divergence (the form of sessions "
                                                "43-45), which the thin layer biases: curvature 3 % (smoothed "
                                                "colour) to 7 % (sharp) high in 2D (docs/model.md)"),
                "curvature_widths": Key("list", default=None, nullable=True, item=Key("float", gt=0), unit="dx",
                                        doc="csf curvature form (ignored by diffuse): two smoothing lengths "
                                            "[h1, h2], h1 < h2, in units of dx, for a two-width curvature: the "
                                            "colour gradient and curvature are computed with the scene's kernel "
                                            "at each, and the force is sigma (a kappa1 n1 - b kappa2 n2), "
                                            "a = h2^2/(h2^2 - h1^2), b = a - 1, which cancels the (h/R)^2 "
                                            "softening of a deformation by the two kernel passes (3D: 1.24 "
                                            "(h/R)^2, docs/model.md). Its passes run on a second neighbour list "
                                            "of the interface's rows at h2's support, and the halo widens to it "
                                            "(the rest of the step keeps the scene's h). h1 >= 1. null: one "
                                            "width, the scene's h"),
                "zero_net_force": Key("bool", default=None, nullable=True,
                                      doc="csf curvature form: take the net capillary force back from the "
                                          "interface particles (by area, one Allreduce per force pass), so that "
                                          "total momentum is conserved: the body force's discrete curvature "
                                          "errors otherwise propel a drop that sits off the lattice's symmetry "
                                          "(docs/model.md). Right for free drops and bubbles; set false where an "
                                          "interface meets a wall (a contact line takes a net force from it). "
                                          "null: true with the curvature form, false where interface.contact_angle "
                                          "is set (a contact line); ignored by diffuse"),
                "colour_smoothing": Key("int", default=1, min=0, max=4,
                                        doc="csf (ignored otherwise): Shepard averages of the colour over the neighbours before its "
                                            "gradient, the interface normal (one pair pass and halo refresh "
                                            "each): the sharp colour's staircase puts the capillary stress on "
                                            "the two particle rows next to the interface, whose jitter is the "
                                            "spurious current; one pass spreads it over about twice the rows "
                                            "(2D static drop, 40 per diameter: spurious Ca 1.9e-3 -> 4.3e-4). "
                                            "0: the sharp colour of sessions 1-18 (docs/model.md)"),
                "tension_calibration": Key("bool", default=True,
                                           doc="diffuse, stress form: scale the Korteweg stress by sigma / sigma_h, "
                                               "sigma_h the tension of the discrete flat-interface equilibrium on "
                                               "the lattice with the SPH gradient and Laplacian (computed once at "
                                               "start; logged). The SPH operators smooth a profile a few dx wide: "
                                               "sigma_h / sigma is 0.86 / 0.94 / 0.97 at eps = 1 / 1.5 / 2 dx "
                                               "(quintic, h = 1.725 dx), 0.76 at the bubble scene's 0.7 dx "
                                               "(docs/model.md). false: the uncorrected stress of sessions 1-17"),
                "equilibrium_start": Key("bool", default=True,
                                         doc="diffuse, fresh start: after the initial relaxation shift C by the "
                                             "Gibbs-Thomson value phi_0 / (2 beta) (phi_0 the relaxed interfaces' "
                                             "mean chemical potential) and relax again, so that the bulk phases "
                                             "start at the curved interfaces' equilibrium; false: pure +-1 bulks, "
                                             "from which a drop gives colour to the ambient until it is "
                                             "saturated and shrinks (static drop, 40 per diameter: R -1.5 %; "
                                             "docs/model.md)"),
                "wall_stress": Key("choice", default="wall", choices=("wall", "mirror"),
                                   doc="diffuse stress form (ignored otherwise): the Korteweg stress a wall "
                                       "neighbour brings into a fluid particle's pair sum. wall: the wall's own, "
                                       "from the gradient of its wetting colour (wall layers with no fluid "
                                       "neighbour keep their colour); mirror: the fluid particle's own stress "
                                       "(a zero-gradient continuation into the wall; the wetting then acts "
                                       "through the colour only). Both exert no force for a uniform stress. "
                                       "The orifice scene's foot: ~1.6 mm, then at the rim, with mirror against "
                                       "~2.1 mm (docs/validation.md, Session 32)"),
                "relax_time": Key("float", default=5.0, min=0,
                                  doc="diffuse, fresh start only: relax the initial sharp colour (+1 / -1) to the "
                                      "equilibrium profile with the Cahn-Hilliard equation alone (particles frozen) "
                                      "for this many interface times eps^2 / (M beta); 0: start sharp"),
            },
            doc="two-phase interface (psph/physics/csf.py, psph/physics/diffuse.py)",
        ),
        "body_force": Key("vector", default=None, nullable=True, length="dim", unit="m/s^2",
                          doc="body force per unit mass, gravity included (default 0)"),
        "fluid": ListOf(FLUID_BLOCK, doc="fluid regions, filled on the lattice in order (a later block does not overwrite)", min_items=1),
        "walls": ListOf(WALL_BLOCK, doc="walls (dummy particles, Adami, Hu & Adams 2012)"),
        "inflow": ListOf(INFLOW_BLOCK, doc="inflow buffers (psph/open_boundaries.py)"),
        "outflow": ListOf(OUTFLOW_BLOCK, doc="outlet zones (psph/open_boundaries.py); faces without walls are "
                                             "open anyway: particles leaving through them are removed"),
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
                "interface_tangential": Key("bool", default=None, nullable=True,
                                            doc="particles next to another phase are shifted tangentially to the "
                                                "interface only (no transport of mass or C across it); null: on "
                                                "when the scene has an interface model"),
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
                "cahn_hilliard_factor": Key("float", default=0.5, gt=0, max=1,
                                            doc="interface.model diffuse: safety factor of the explicit "
                                                "Cahn-Hilliard limit (1: the stability bound)"),
                "cahn_hilliard": Key("choice", default="auto", choices=("auto", "coupled", "subcycled"),
                                     doc="interface.model diffuse: coupled: C is integrated with the state and the "
                                         "explicit Cahn-Hilliard limit is one of the time-step limits; subcycled: "
                                         "the hydrodynamic step ignores that limit and C takes as many explicit "
                                         "Cahn-Hilliard sub-steps per step as it needs (particles frozen at the "
                                         "corrector's positions); auto: subcycled where the mobility's limit on the "
                                         "lattice is below the acoustic one, else coupled"),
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
                "skin": Key("float", default=0.1, min=0, max=1,
                            doc="neighbour-list skin as a fraction of the kernel support; the list and the "
                                "ghosts are reused over steps until a particle moved half of it"),
            },
            doc="domain decomposition",
        ),
        "diagnostics": Section({"bubbles": BUBBLES, "drop": DROP}, doc="optional run-time diagnostics (off unless enabled)"),
    }
)


# the capillary-force forms each interface model has (interface.form)
INTERFACE_FORMS = {"csf": ("stress", "curvature"), "diffuse": ("stress", "potential")}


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
    if eos["transport_velocity"]:
        if cfg["density"]["method"] != "summation":
            raise ctx.error(("eos", "transport_velocity"),
                            "needs density.method summation (the continuity equation would integrate the "
                            "momentum velocity, not the one the particles move with)")
        if eos["background_pressure"] < 0:
            raise ctx.error(("eos", "background_pressure"),
                            f"must be >= 0 with eos.transport_velocity, got {eos['background_pressure']:g}")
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
            n = ext[a] / dx
            if f[1] == "+" and abs(n - round(n)) > 1e-6 * max(n, 1):
                # The lattice fills whole spacings from the lower face, and the wall layers
                # continue it: a wall on the upper face would stand off the face, and a
                # channel would be narrower (or wider) and off-centre.
                nn = max(int(round(n)), 1)
                raise ctx.error(("walls", i, "faces"),
                                f"face {f} carries a wall, but the domain's {f[0]} length {ext[a]:g} is {n:.6g} "
                                f"spacings (dx {dx:g}): the particles fill whole spacings from the {f[0]}- "
                                f"face, so this wall would stand at {f[0]} = {lo[a] + nn * dx:g} instead of "
                                f"{hi[a]:g}; make the length a whole number of spacings")
        if w["shape"] is not None:
            try:
                build_shape(w["shape"], dim, "shape")
            except ShapeError as e:
                raise ctx.error(("walls", i) + tuple(e.path.split(".")), str(e)) from None
        if w["velocity"] is None:
            w["velocity"] = [0.0] * dim
    itf = cfg["interface"]
    if isinstance(itf["form"], dict):  # a form per model: the one in use (the resolved config holds a string)
        itf["form"] = itf["form"].get(itf["model"], "stress")
    if itf["model"] == "none" and itf["normal_smoothing"]:
        raise ctx.error(("interface", "normal_smoothing"), "acts on the csf stress form; interface.model is 'none'")
    if itf["model"] == "none" and itf["zero_net_force"]:
        raise ctx.error(("interface", "zero_net_force"), "acts on the csf curvature form; interface.model is 'none'")
    if itf["model"] == "none" and itf["curvature_widths"] is not None:
        raise ctx.error(("interface", "curvature_widths"), "acts on the csf curvature form; interface.model is "
                                                          "'none'")
    if itf["model"] == "none" and itf["artificial_stress"] > 0.0:
        raise ctx.error(("interface", "artificial_stress"), "acts on an interface's tension; interface.model is "
                                                           "'none' (set model csf or diffuse, or leave it at 0)")
    if itf["model"] != "none":
        if len(phases) != 2:
            raise ctx.error(("interface", "model"),
                            f"'{itf['model']}' needs exactly two phases, 'phases' defines {len(phases)}")
        if itf["liquid"] not in phases:
            raise ctx.error(("interface", "liquid"), f"must name one of the phases ({', '.join(phases)}), "
                                                     f"got {itf['liquid']!r}")
        if not itf["sigma"] > 0.0:
            raise ctx.error(("interface", "sigma"), f"must be > 0 with interface.model '{itf['model']}'")
        allowed = INTERFACE_FORMS[itf["model"]]
        if itf["form"] not in allowed:
            raise ctx.error(("interface", "form"), f"'{itf['form']}' is not a form of interface.model "
                                                   f"'{itf['model']}' (one of: {', '.join(allowed)})")
        if itf["normal_smoothing"] and (itf["model"] != "csf" or itf["form"] != "stress"):
            raise ctx.error(("interface", "normal_smoothing"), f"acts on the csf stress form only; interface is "
                                                              f"{itf['model']} / {itf['form']}")
        if itf["zero_net_force"] is None or itf["model"] != "csf":  # (ignored by diffuse, like colour_smoothing,
            # so a file runs with both); off where a contact angle makes a contact line, which takes a
            # net force from the wall (csf (5z))
            itf["zero_net_force"] = (itf["model"] == "csf" and itf["form"] == "curvature"
                                     and itf["contact_angle"] is None)
        elif itf["zero_net_force"] and itf["form"] != "curvature":
            raise ctx.error(("interface", "zero_net_force"), f"acts on the csf curvature form only (the stress "
                                                            f"form conserves momentum pair by pair); "
                                                            f"interface.form is '{itf['form']}'")
        if itf["curvature_widths"] is not None and itf["model"] == "csf":
            cw = itf["curvature_widths"]
            if itf["form"] != "curvature":
                raise ctx.error(("interface", "curvature_widths"), f"acts on the csf curvature form only; "
                                                                  f"interface.form is '{itf['form']}'")
            if len(cw) != 2 or not cw[0] < cw[1]:
                raise ctx.error(("interface", "curvature_widths"), f"must be two smoothing lengths [h1, h2] "
                                                                  f"in units of dx with h1 < h2, got {cw!r}")
            if itf["contact_angle"] is not None:  # (its rows keep no wall neighbour: (1w) would not act)
                raise ctx.error(("interface", "curvature_widths"), "is not combined with interface.contact_angle "
                                                                  "on csf: the two-width list keeps no wall "
                                                                  "neighbours, so the wall condition (1w) could "
                                                                  "not act; use one width")
            if cw[0] < 1.0:
                raise ctx.error(("interface", "curvature_widths"), f"h1 = {cw[0]:g} dx: a width under one "
                                                                  f"particle spacing sees too few neighbours "
                                                                  f"for a colour gradient (use h1 >= 1)")
            from .kernels.smoothing import get_kernel

            reach = get_kernel(cfg["resolution"]["kernel"]).support * cw[1] * cfg["resolution"]["dx"]
            side = float((hi - lo).min())
            if reach >= 0.5 * side:
                raise ctx.error(("interface", "curvature_widths"), f"h2 = {cw[1]:g} dx gives a kernel support "
                                                                  f"of {reach:.4g} m, not under half the "
                                                                  f"domain's shortest side ({side:.4g} m)")
        if itf["artificial_stress"] > 0.0 and itf["form"] != "stress":
            raise ctx.error(("interface", "artificial_stress"), f"acts on the stress form's tension only; "
                                                               f"interface.form is '{itf['form']}'")
        if itf["model"] == "diffuse" and itf["width"] is not None and itf["width"] < 0.5 * cfg["resolution"]["dx"]:
            raise ctx.error(("interface", "width"), f"{itf['width']:g} m is under half the particle spacing "
                                                    f"({cfg['resolution']['dx']:g} m): the profile cannot be resolved")
    ax = cfg["parallel"]["axis"]
    if ax is not None and ax >= dim:
        raise ctx.error(("parallel", "axis"), f"must be < dim = {dim}, got {ax}")
    if cfg["output"]["dir"] is None:
        cfg["output"]["dir"] = f"runs/{cfg['name']}"
    if cfg["output"]["snapshot_every"] is None:
        cfg["output"]["snapshot_every"] = (t["end"] - t["start"]) / 10.0
    _open_boundary_and_diagnostics_checks(cfg, ctx)


def _open_boundary_and_diagnostics_checks(cfg: dict, ctx) -> None:
    from .diagnostics.bubbles import check_config as check_bubbles
    from .open_boundaries import check_config as check_open

    check_open(cfg, ctx)
    check_bubbles(cfg, ctx)
    from .diagnostics.drops import check_config as check_drop

    check_drop(cfg, ctx)
