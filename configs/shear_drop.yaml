# Drop in simple shear, 3D (issue 7, the paper's shear-drop scene): a spherical
# drop of radius a midway between two plates moving at -U (y-) and +U (y+),
# periodic in x (flow) and z (vorticity); shear rate G = U / H (H: half gap).
# Capillary number Ca = mu_m G a / sigma, Reynolds number Re = rho G a^2 / mu_m,
# viscosity ratio lam = mu_d / mu_m; every other value follows from the params
# (--set params.Ca=0.2, params.lam=0.5, params.N=16 ...).
#
#        y = +H  ==========================>  +U  (wall)
#                      .-''-.
#                     (  a   )  drop, centre (Lx/2, 0, Lz/2); its major axis
#                      '-..-'   tilts from the flow (x) towards +y
#        y = -H  <==========================  -U  (wall)
#                x = 0 ......... periodic ......... x = Lx   (z periodic too)
#
# Reference (Taylor 1932/1934, small Ca, unbounded Stokes flow; VALIDATION.md):
#   D = (L - B)/(L + B) = Ca (19 lam + 16) / (16 lam + 16)
#   theta = pi/4 - Ca (2 lam + 3)(19 lam + 16) / (80 (1 + lam))
#   Ca = 0.1, lam = 1: D = 0.109, theta = 38.7 deg.  Breakup above Ca_c ~ 0.42.
# The scene is confined (a/H = 1/3) and periodic (images 6a apart along x,
# 4a along z), which raises D above the unbounded value: measured at N = 10
# over three gaps (params.HR = 3, 4, 5; session 34), D = D_inf (1 + 1.86 (a/H)^3),
# the form of Shapira & Haber's (1990) wall correction, i.e. x 1.069 at this gap.
# The reference printed is Taylor's unbounded value.
#
# Units: a = 1, G = 1, mu_m = 1 (dimensionless).  At Re = 0.1 the viscous
# limit 0.125 h^2 / nu binds the time step of weakly compressible SPH (Re is
# what sets the cost: steps per shear time = 8 (a/h)^2 / Re); the sound speed
# is raised to 2 nu / h, where the acoustic limit equals the viscous one
# (Mach G H / c = 0.045 for free; the Laplace pressure 2 sigma / a is 4.5 % of
# rho c^2).  `python -m psph check` reports the acoustic limit as binding: it
# is the viscous one plus the |v|_max term.  Background pressure 0.5 sigma / h
# (docs/model.md, CSF departure 4; sigma / h until session 6): above the
# interface layer's pressure dip (~sigma / (2 h)) and low enough that the drop
# settles -- p_b acts on the sheared particles as an elastic restoring stress
# of order p_b; at sigma / h D and theta keep wandering (docs/validation.md).
# The flow starts as the linear shear profile, the drop as a sphere.
#
# Measured (csf, 1 rank; session 34's runs on 2 ranks; means over G t in [1.5, 2]; Taylor D = 0.109,
# theta = 38.7 deg):
#   N = 10 (this file): D = 0.133 (+21 %), theta = 38.9 deg, a plateau to
#     +-0.0002 over G t 1.5-2 (852 s on a shared core); it is not steady beyond:
#     on to G t = 5 D wanders between 0.131 and 0.140 (mean 0.136, +24 %) and
#     theta falls to 35.6-36.6 deg (session 34);
#   N = 12 (--set params.N=12, 36,288 particles): D = 0.124 (+14 %), 39.8 deg;
#   N = 14 (--set params.N=14, 56,448 particles, 3,594 steps): D = 0.124
#     (+14 %), theta = 40 deg;
#   N = 14 in a wider gap (--set params.N=14 --set params.HR=5.0, 89,376
#     particles, 47 min to G t = 2 on 2 ranks; session 39): D = 0.1186 (+8.4 %),
#     theta 40.45 deg; unbounded +6.8 %: no gain over N = 12;
#   unbounded (the wall factor 1.069 divided out): +13.5 % at N = 10,
#     +6.2 % at N = 12; the periodic images lower D by ~1.3 % (a 9a x 6a cell,
#     --set params.LR=9 --set params.WR=6), so ~+7.6 % with both removed:
#     the 5 % target is missed by 1-3 points at N = 12;
#   critical Ca (session 40; --set params.N=8 --set params.LR=10
#     --set params.Ca=CA, to G t = 12): 0.26 / 0.28 steady (D 0.46 / 0.53),
#     0.32 / 0.34 stretch without end, 0.30 creeps: Ca_c 0.30 +- 0.02 against 0.42, the
#     over-deformation above; no breakup reached; at N = 10, 0.34 stretches with this
#     file's numerics and with the quintic's curvature form alike (session 44);
#   the drift after G t = 2 is the interface's own shape (session 40) and
#   not the particles' disorder (session 39):
#     particle shifting keeps the interface regular and D drifts as much, 2 %
#     higher; the transport velocity drifts faster (0.148 at G t 4-5);
#   sigma / h at N = 10 (the earlier default): 0.131, theta 40.7 deg and still
#     moving; a wider gap and cell (2H = 10a, 8a x 5a) changes D by -4..-7 %
#     at equal times and does not settle either.
# Of the +21 % at N = 10, +6.9 % is the walls; the capillary force itself is near
# sigma's on the run's own arrangement (K 0.96-1.00 once the interface layer has
# settled, session 40; the lattice's 0.90 of session 15 holds only while the
# start's lattice lasts), so with the images and the drop's size ~+8 % is
# explained and ~12 points are not; D does not fall further from N = 12 to 14
# (docs/validation.md, "Session 34", "Session 40").
# Session 41: the same drop relaxing at rest (scripts/relaxing_drop.yaml) shows where
# they are: with the quintic spline (--set resolution.kernel=quintic_spline
# --set params.hf=1.8; here D 0.1375, +26 %) it relaxes as one exponential 1.40-1.42 x
# slower than Stokes in this box (~1.13 x after the capillary stiffness and the box, the
# same at N = 10, 12 and 14),
# and D = 0.90 G tau_SPH / 2: the excess is the drop's slow viscous response to the
# capillary force, not the shear's drive; with this file's cubic spline the relaxing
# drop remembers its starting lattice and goes past the sphere.
# Session 43 corrects that reading: in a periodic cube, parted by the reciprocal
# theorem (scripts/relaxing_drop_flow.py --drive), the slow part is the capillary
# force's restoring drive (stress form 0.79 / 0.84 / 0.89 of the sharp force's at
# N = 10 / 12 / 14, the curvature form 0.82 / 0.89 / 0.96), not the viscous response
# (1-6 % fast), and ~12 % of the 1.4 x is the sharp drop's own finite-D slowing.
# With --set resolution.kernel=quintic_spline --set params.hf=1.8
# --set interface.form=curvature this scene gives D 0.1279 / 0.1213 / 0.1219
# (+16.9 / +10.9 / +11.5 %) at N = 10 / 12 / 14, ~+4 % after the walls' share
# (docs/validation.md "Session 43"). Session 44 remeasured the walls for it
# (--set params.HR=4|5): D = D_inf (1 + 1.6 (a/H)^3), unbounded +10.5 % at N = 10 and
# +4.6 % at N = 12 (the 5 % target met, at the line; angle 39.2 deg at a/H = 1/5), while
# Taylor's D is exact to O(Ca^3). Session 45, N = 14 at a/H = 1/5 (mpirun -n 2, 27 min):
# D 0.1159, 38.55 deg; unbounded +4.4 % (k = 1.83): D no longer falls from 12 to 14. Not the default: it costs 1.6 x this file's numerics,
# the DI drop is worse with the quintic (D 0.1421, 36.4 deg), its 3D static drop is 4 %
# off Laplace; the curvature form's net force, which propelled an off-centre drop
# (session 44), has been taken back from the interface since session 45
# (interface.zero_net_force, on with that form: total momentum to round-off, this
# file's centred drop unchanged, an off-centre one drifting less than the stress
# form's). The cubic's
# curvature form alone (--set interface.form=curvature) gives D 0.1144 at N = 12, but
# an angle (41.3 deg) that contradicts that D, and D still falling: not adopted.
# (interface.form may also map each model to a form: {csf: curvature, diffuse: stress}.)
# Session 46: every curvature-form figure above used Adami et al.'s curvature
# divergence, whose curvature is ~4 % high in 3D at 10-14 per diameter (docs/model.md
# CSF departure 9). With the tangential divergence, the form's default since then,
# N = 12 gives D 0.1322 (a/H = 1/3) / 0.1261 (1/5): unbounded +13.8 % over Taylor,
# worse than this file's stress form (+6.2 %), and N = 14 (session 47) 0.1338 / 0.1274,
# unbounded +14.8 %: no closer; --set
# interface.curvature_divergence=adami reproduces sessions 43-45.
# Session 48: with --set "interface.curvature_widths=[2.2, 2.8]" as well (a two-width curvature
# that cancels the kernel passes' softening, docs/model.md CSF departure 10; 1.26 x per step)
# N = 12 gives D 0.1053 (a/H = 1/3) / 0.1002 (1/5), unbounded -9.6 % under Taylor, 39.4 deg;
# D follows 1/K on the run's own arrangement in both forms (the one width's K falls from
# 0.92 to 0.80-0.83 in the flow, which is its late rise of D); 1.5 / 2.2 dx gives +45 %.
# Ca = 0.38 / 0.40 at lam = 0.5 (N = 10, sigma / h, G t = 10) keep elongating
# (D 0.59 / 0.63, no breakup): no steady shape at this
# resolution and periodic length (the drop spans 4.6 a of the 6 a cell); those
# runs used the Morris viscous form, since session 8 viscosity.form auto takes
# the full form at lam != 1 (docs/model.md).  With the current defaults
# (session 29, --set params.Ca=0.38 --set params.lam=0.5): D 0.646 at G t = 6,
# still growing by 0.03 per shear time; with --set params.LR=10 (a 10 a cell)
# 0.684 at 6 and 0.755 at 8, growing: the longer cell deforms MORE, so the
# short cell is not what keeps the shape from settling; N >= 14 with
# LR >= 14 is the run to try (a cluster job).  Run it:
#   python -m psph configs/shear_drop.yaml --end-time 1.0        (drops.csv, drops.png)
#   python -m psph configs/shear_drop.yaml --restart latest      (on to t = 2)
#   python -m psph configs/shear_drop.yaml --set interface.model=diffuse
#   mpirun -n 2 python -m psph configs/shear_drop.yaml --walltime 2h   (restart: --restart latest)
# Cost: ~21,600 particles, ~1,860 steps to t = 2 (python -m psph check); about
# 15 min on one core of the 2-core project machine (852 s with other runs beside it).
name: shear_drop
dim: 3
params:
  Ca: 0.1              # capillary number mu_m G a / sigma
  Re: 0.1              # Reynolds number rho G a^2 / mu_m
  lam: 1.0             # viscosity ratio mu_d / mu_m
  a: 1.0               # drop radius
  G: 1.0               # shear rate
  mu_m: 1.0            # matrix viscosity
  N: 10                # particles per drop diameter
  HR: 3.0              # half gap H / a (walls at y = -H, +H)
  LR: 6.0              # periodic length Lx / a (flow)
  WR: 4.0              # periodic length Lz / a (vorticity)
  hf: 1.5              # h / dx
  H: "HR*a"
  U: "G*H"             # wall speed
  sigma: "mu_m*G*a/Ca"
  rho: "Re*mu_m/(G*a*a)"
  mu_d: "lam*mu_m"
  dx: "2*a/N"
  h: "hf*dx"
  c0: "maximum(10*U, 2*maximum(mu_m, mu_d)/(rho*h))"   # acoustic limit = viscous limit (or Mach 0.1)
  D_taylor: "Ca*(19*lam + 16)/(16*lam + 16)"
  theta_taylor: "(pi/4 - Ca*(2*lam + 3)*(19*lam + 16)/(80*(1 + lam)))*180/pi"
domain:
  lo: [0.0, "-H", 0.0]
  hi: ["LR*a", "H", "WR*a"]
  periodic: [true, false, true]
resolution:
  dx: dx
  h_factor: hf
  kernel: cubic_spline
phases:
  matrix: {rho0: rho, mu: mu_m}
  drop: {rho0: rho, mu: mu_d}
eos:
  sound_speed: c0
  background_pressure: "0.5*sigma/h"   # see the header: p_b stiffens a sheared particle arrangement
interface:
  model: csf
  sigma: sigma
  liquid: drop
  colour_smoothing: 0  # the sharp colour: at 10 per diameter the smoothed default (session 19) is
                       # wide against the drop: D 0.1445 (+32 % vs Taylor) against 0.1327 (+21 %)
  form: stress
  # (diffuse only; csf ignores both) width eps = 0.7 dx and mobility M = 0.03 h^2 / mu_m, i.e. a
  # diffusion length sqrt(M mu_m) = 0.26 dx against eps: at 10 per diameter a profile eps = h wide
  # with M ten times smaller froze the colour into the particles, and the drop lost its internal
  # circulation (session 26, docs/validation.md and docs/model.md).  Measured (session 26, N = 10):
  # D 0.1395 (+28 % against Taylor; CSF +21 %), angle 38.7 deg (Taylor 38.7) at N = 10;
  # with eps = h and M / 10: D 0.206 (+88 %), 35.5 deg.
  # The code's automatic mobility (the largest the acoustic step allows) dissolves the drop
  # (2D, 12 per diameter, eps = h: -63 % of its volume over G t = 5); so does M x 100 at eps = h in
  # configs/poiseuille_drop.yaml (session 26; not run in this scene).
  width: "0.7*dx"
  mobility: "0.03*h*h/mu_m"
fluid:
  # the drop: centre (LR a / 2, 0, WR a / 2), radius a (shape numbers may be expressions of params)
  - shape: {difference: [{all: true}, {sphere: {center: ["LR*a/2", 0.0, "WR*a/2"], radius: a}}]}
    phase: matrix                # first block: the walls take its phase
    velocity: ["G*y", 0.0, 0.0]
  - shape: {sphere: {center: ["LR*a/2", 0.0, "WR*a/2"], radius: a}}
    phase: drop
    velocity: ["G*y", 0.0, 0.0]
walls:
  - faces: [y-]
    velocity: ["-U", 0.0, 0.0]
  - faces: [y+]
    velocity: [U, 0.0, 0.0]
diagnostics:
  drop:
    enabled: true
    phase: drop
    every: 0.02                  # 1/50 of a shear time 1/G
    flow_axis: 0
    gradient_axis: 1
    reference_D: D_taylor
    reference_angle: theta_taylor
time:
  end: 2.0                       # 2 shear times (drop relaxation time ~ 2.2 Ca / G = 0.22)
output:
  snapshot_every: 0.25
  fields: [gid, x, v, rho, p, kind, phase, C]
  checkpoint_every_seconds: 300.0
