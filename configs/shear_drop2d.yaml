# 2D drop in simple shear (a quick look at issue 7's 3D shear-drop scene,
# configs/shear_drop.yaml): a circular drop of radius a midway between two
# plates moving at -U (y-) and +U (y+), periodic in x; shear rate G = U / H.
# Capillary number Ca = mu_m G a / sigma, Reynolds number Re = rho G a^2 / mu_m,
# viscosity ratio lam = mu_d / mu_m; every other value follows from the params.
#
#        y = +H  ==========================>  +U  (wall)
#                      .-''-.
#                     (  a   )  drop, centre (Lx/2, 0), tilts towards +45 deg
#                      '-..-'
#        y = -H  <==========================  -U  (wall)
#                x = 0 ......... periodic ......... x = Lx
#
# Reference: none in 2D.  Taylor's D = Ca (19 lam + 16) / (16 lam + 16) and
# theta = pi/4 - Ca (2 lam + 3)(19 lam + 16) / (80 (1 + lam)) are for a 3D drop
# (sphere) and do NOT hold for a circular cylinder; the 2D numbers are for
# looking at the flow and the monitor, not for validation (configs/shear_drop.yaml is).
#
# Units: a = 1, G = 1, mu_m = 1 (dimensionless).  Low Re in weakly compressible
# SPH: the viscous limit 0.125 h^2 / nu binds; the sound speed is raised to
# 2 nu / h, where the acoustic limit equals it (Mach G H / c = 0.05 for free),
# which also keeps the Laplace pressure sigma / a under 2 % of rho c^2.
# Background pressure sigma / h (docs/model.md, CSF departure 4).  The flow
# starts as the linear shear profile (no start-up transient).
#
# Measured (csf, 12 per diameter, 2,592 particles, 6,717 steps, 209 s on one
# busy core): D = 0.09 at G t = 0.5, drifting to 0.12-0.14 by G t = 5, the
# angle wandering between 32 and 50 deg (no target in 2D; docs/validation.md,
# "Shear drop").  Run it:
#   python -m psph configs/shear_drop2d.yaml            (drops.csv, drops.png)
#   python -m psph configs/shear_drop2d.yaml --set interface.model=diffuse
#   python -m psph configs/shear_drop2d.yaml --set params.Ca=0.2
# Cost: `python -m psph check configs/shear_drop2d.yaml` (about 6,400 steps to t = 5).
name: shear_drop2d
dim: 2
params:
  Ca: 0.1              # capillary number mu_m G a / sigma
  Re: 0.1              # Reynolds number rho G a^2 / mu_m
  lam: 1.0             # viscosity ratio mu_d / mu_m
  a: 1.0               # drop radius
  G: 1.0               # shear rate
  mu_m: 1.0            # matrix viscosity
  N: 12                # particles per drop diameter
  HR: 4.0              # half gap H / a (walls at y = -H, +H)
  LR: 8.0              # periodic length Lx / a
  hf: 1.5              # h / dx
  H: "HR*a"
  U: "G*H"             # wall speed
  sigma: "mu_m*G*a/Ca"
  rho: "Re*mu_m/(G*a*a)"
  mu_d: "lam*mu_m"
  dx: "2*a/N"
  h: "hf*dx"
  c0: "maximum(10*U, 2*maximum(mu_m, mu_d)/(rho*h))"   # acoustic limit = viscous limit (or Mach 0.1)
domain:
  lo: [0.0, "-H"]
  hi: ["LR*a", "H"]
  periodic: [true, false]
resolution:
  dx: dx
  h_factor: hf
  kernel: cubic_spline
phases:
  matrix: {rho0: rho, mu: mu_m}
  drop: {rho0: rho, mu: mu_d}
eos:
  sound_speed: c0
  background_pressure: "sigma/h"
interface:
  model: csf
  sigma: sigma
  liquid: drop
  form: stress
  # (diffuse only; csf ignores it) Cahn-Hilliard mobility M = 0.003 eps^2 / mu_m with eps = h:
  # the code's automatic mobility (the largest the acoustic step allows) dissolves the drop
  # (2D, 12 per diameter: -63 % of its volume over G t = 5; this value: -7 %;
  # docs/validation.md, "Shear drop"); M ~ eps^2 is the sharp-interface scaling.
  mobility: "0.003*h*h/mu_m"
fluid:
  # shapes take numbers only (no expressions): centre (LR a / 2, 0), radius a -- edit with a or LR
  - shape: {difference: [{all: true}, {circle: {center: [4.0, 0.0], radius: 1.0}}]}
    phase: matrix                # first block: the walls take its phase
    velocity: ["G*y", 0.0]
  - shape: {circle: {center: [4.0, 0.0], radius: 1.0}}
    phase: drop
    velocity: ["G*y", 0.0]
walls:
  - faces: [y-]
    velocity: ["-U", 0.0]
  - faces: [y+]
    velocity: [U, 0.0]
diagnostics:
  drop:
    enabled: true
    phase: drop
    every: 0.02                  # 1/50 of a shear time 1/G
    flow_axis: 0
    gradient_axis: 1
time:
  end: 5.0                       # 5 shear times (drop relaxation time 2.2 Ca / G = 0.22)
output:
  snapshot_every: 0.5
  fields: [gid, x, v, rho, p, kind, phase, C]
