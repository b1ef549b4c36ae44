# Drop in plane Poiseuille flow, 3D (issue 7, the paper's third scene): a
# spherical drop of radius a on the centreline between two no-slip plates
# (y = -H, +H; H the half gap), driven by a body force along x; periodic in x
# (flow) and z.  Centreline speed of the drop-free flow U_c = F H^2 / (2 nu_m),
# capillary number Ca = mu_m U_c / sigma, Reynolds number Re = rho U_c a / mu_m,
# viscosity ratio lam = mu_d / mu_m, size aH = a / H; every other value follows
# from the params (--set params.lam=0.5, params.aH=0.625, params.N=14 ...).
# The gap 2H = N dx / aH must be a whole number of spacings, i.e. N / aH an
# integer (N = 10: aH = 1/3, 0.4, 0.5, 0.625, 5/7, 0.8; `check` refuses others:
# the wall would not stand at y = +H).  scripts/poiseuille_drop_sweep.py runs
# the size x Ca sweep of docs/validation.md.
#
#        y = +H  ===============================  (wall)
#                 ---->  ----->  ------>  ----->   u = U_c (1 - y^2/H^2)
#                      .-''-.
#                     (  a   ) ====> U_d          drop on the centreline
#                      '-..-'
#                 ---->  ----->  ------>  ----->
#        y = -H  ===============================  (wall)
#                x = 0 ...... periodic ...... x = Lx    (z periodic too)
#
# Reference (small-drop limit, Stokes flow; Griggs, Zinchenko & Davis 2007;
# VALIDATION.md): U_d / U_c = 1 - lam (a/H)^2 / (3 lam + 2); at lam = 1 and
# a/H = 0.5: 0.95 (U_d = 0.95 U_c).  At lam = 1 this equals the mean of the
# undisturbed profile over the sphere, 1 - <y^2>/H^2 = 1 - (a/H)^2 / 5: the
# measurement then tests the two-phase flow solver (no interface disturbance
# of the velocity), a viscosity ratio away from 1 tests the drop physics.
# The drop is confined (a/H = 0.5) and periodic (images 3H apart along x, 2H
# along z); deformation grows with Ca.
#
# Units: a = 1, U_c = 1, mu_m = 1 (dimensionless).  At Re = 0.1 the viscous
# limit binds (sound speed raised to 2 nu / h, where the acoustic limit equals
# it; `check` reports it as acoustic: the viscous one plus the |v| term).
# The flow starts as the drop-free parabola, the drop as a sphere.
# drops.csv's vx is the drop's mass-weighted mean velocity; cx is continuous
# (unwrapped across the periodic boundary), so its slope is U_d as well.
#
# Measured (csf, N = 10 per diameter, 1 rank, 824 s, p_b sigma/h): U_d = 0.952 U_c over
# t in [1.13, 1.5] (reference 0.95: +0.3 %; a plateau: run on to t = 4 the drop slows from
# t ~ 2.4 to 0.915 of the centreline over t >= 3, the rigid sphere's 0.917, session 26; for runs
# past t ~ 2.4: --set eos.transport_velocity=true --set eos.background_pressure=0, no slowing, 0.948
# at lam = 1 and 0.973 at lam = 0.25 over t >= 3; with "eos.background_pressure=0.5*sigma/h"
# instead 0.945 at lam = 1 but 0.954 at lam = 0.25, still slowing, sessions 26-28); U_d / U_c with U_c the matrix's
# centreline speed measured far from the drop in the same run: 0.941-0.952 at
# every snapshot (the channel flow itself rings by +-4 % early on; the drop
# follows it); D = 0.002; the same at this file's p_b 0.5 sigma/h (session 7):
# 0.952 U_c.  At lam = 0.25 (--set params.lam=0.25; reference 0.977) the
# Morris viscous form gave U_d = 1.018 U_c, faster than the centreline; the
# full form (viscosity.form auto picks it at lam != 1, session 8; 2,223
# steps) gives 0.982 U_c, 0.997 of the measured centreline speed: within
# 0.5 / 2.0 % (docs/validation.md, "Poiseuille drop").  Sizes x Ca
# (scripts/poiseuille_drop_sweep.py; a/H = 1/3 ... 5/7, Ca = 0.1 ... 0.9):
# small drops within 0.8 % of the limit at every Ca; large drops deform more
# with Ca into a bullet (pointed front, flattened rear) and move faster
# (U_d / U_c 0.889 -> 0.907 at a/H = 0.625, Ca 0.1 -> 0.5).  Run it:
#   python -m psph configs/poiseuille_drop.yaml                  (drops.csv, drops.png)
#   python -m psph configs/poiseuille_drop.yaml --set interface.model=diffuse
# Cost: ~15,600 particles, ~1,350 steps to t = 1.5 (python -m psph check);
# about 13 min on one busy core of the 2-core project machine.
name: poiseuille_drop
dim: 3
params:
  Ca: 0.1              # capillary number mu_m U_c / sigma
  Re: 0.1              # Reynolds number rho U_c a / mu_m
  lam: 1.0             # viscosity ratio mu_d / mu_m
  aH: 0.5              # drop radius / half gap
  a: 1.0               # drop radius
  Uc: 1.0              # centreline speed of the drop-free flow
  mu_m: 1.0            # matrix viscosity
  N: 10                # particles per drop diameter
  LR: 6.0              # periodic length Lx / a (flow)
  WR: 4.0              # periodic length Lz / a
  hf: 1.5              # h / dx
  H: "a/aH"
  sigma: "mu_m*Uc/Ca"
  rho: "Re*mu_m/(Uc*a)"
  mu_d: "lam*mu_m"
  F: "2*mu_m*Uc/(rho*H*H)"          # body force per unit mass
  dx: "2*a/N"
  h: "hf*dx"
  c0: "maximum(10*Uc, 2*maximum(mu_m, mu_d)/(rho*h))"
  Ud_ref: "Uc*(1 - lam*aH*aH/(3*lam + 2))"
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
  background_pressure: "0.5*sigma/h"   # as the shear drops: p_b stiffens a sheared particle arrangement (docs/model.md)
interface:
  model: csf
  sigma: sigma
  liquid: drop
  colour_smoothing: 0  # the sharp colour this scene's figures were measured with (docs/validation.md);
                       # the smoothed default (session 19) is not yet measured here
  form: stress
  # (diffuse only; csf ignores both) width eps = 0.7 dx and mobility M = 0.03 h^2 / mu_m, i.e. a
  # diffusion length sqrt(M mu_m) = 0.26 dx against eps: at 10 per diameter a profile eps = h wide
  # with M ten times smaller froze the colour into the particles, and the drop lost its internal
  # circulation (session 26, docs/validation.md and docs/model.md).  Measured (session 26, N = 10):
  # U_d 0.943 U_c at lam = 1 over t in [1.13, 1.5] (0.949 of the measured centreline speed;
  # small-drop limit 0.950) and 0.989 at lam = 0.25 (0.977); with eps = h and M / 10 the drop moved
  # as a rigid sphere (0.917 of the centreline, the rigid limit 0.917).  On to t = 4 both models'
  # drops slow from t ~ 2.4 to the rigid sphere's speed (DI 0.918, CSF 0.915 of the centreline
  # over t >= 3; with --set eos.transport_velocity=true --set eos.background_pressure=0 neither
  # drop slows: CSF 0.948 / 0.973, DI 0.964 / 0.972 at lam = 1 / 0.25 (0.950 / 0.977) of the centreline
  # over t >= 3, but the DI drop's C > 0 volume falls 7 % from t = 2 to 4 with it; with
  # --set "eos.background_pressure=0.5*sigma/h" instead DI gives 0.947 / 0.972 and keeps its volume
  # (-0.8 % / -2.3 %) (sessions 27-28; docs/validation.md "Session 26" §2, "Session 27" §2, "Session 28"
  # §2).  For DI runs past t ~ 2.4 use it (CSF: the transport pressure rho c^2, background_pressure=0).
  # The code's automatic mobility (the largest the acoustic step allows) dissolves the drop
  # (2D, 12 per diameter, eps = h: -63 % of its volume over G t = 5); M x 100 at eps = h too.
  width: "0.7*dx"
  mobility: "0.03*h*h/mu_m"
body_force: [F, 0.0, 0.0]
fluid:
  # the drop: centre (LR a / 2, 0, WR a / 2), radius a (shape numbers may be expressions of params)
  - shape: {difference: [{all: true}, {sphere: {center: ["LR*a/2", 0.0, "WR*a/2"], radius: a}}]}
    phase: matrix                # first block: the walls take its phase
    velocity: ["Uc*(1 - y*y/(H*H))", 0.0, 0.0]
  - shape: {sphere: {center: ["LR*a/2", 0.0, "WR*a/2"], radius: a}}
    phase: drop
    velocity: ["Uc*(1 - y*y/(H*H))", 0.0, 0.0]
walls:
  - faces: [y-, y+]
diagnostics:
  drop:
    enabled: true
    phase: drop
    every: 0.01
    flow_axis: 0
    gradient_axis: 1
    reference_velocity: Ud_ref
time:
  end: 1.5                       # 3.75 viscous times H^2 / nu_m, 1.5 convective times a / U_c
output:
  snapshot_every: 0.25
  fields: [gid, x, v, rho, p, kind, phase, C]
  checkpoint_every_seconds: 300.0
