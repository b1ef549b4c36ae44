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
# Background pressure 0.5 sigma / h (docs/model.md, CSF departure 4): it
# still covers the interface layer's pressure dip (~sigma / (2 h)), and it is
# low enough not to stiffen the particle arrangement -- p_b acts on the
# sheared particles as an elastic restoring stress of order p_b (session 6:
# at sigma / h the drop's D drifts 0.09 -> 0.14 and its angle swings 32-50
# deg; at 2 sigma / h it turns past 45 deg and un-deforms like an elastic
# body).  What matters is p_b against the flow's stresses (mu G = 1,
# sigma / a = 10): at N = 24, 0.5 sigma / h (= 40, the N = 12 value of
# sigma / h) swings the angle again; lower it with the resolution, or use
# --set eos.transport_velocity=true --set eos.background_pressure=0.
# The flow starts as the linear shear profile (no start-up transient).
#
# Measured (csf, 12 per diameter, 2,592 particles, 6,717 steps, to G t = 5,
# one core, means over G t in [3.75, 5]): D = 0.109 +- 0.001, angle 37.5 +-
# 1.0 deg (at sigma / h, the earlier default: 0.129 +- 0.010 and drifting;
# transport velocity: 0.109 +- 0.002, 35.4 deg).  No target in 2D
# (docs/validation.md, "Shear drop").  Run it:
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
  background_pressure: "0.5*sigma/h"   # see the header: p_b stiffens a sheared particle arrangement
interface:
  model: csf
  sigma: sigma
  liquid: drop
  colour_smoothing: 0  # the sharp colour this scene's figures were measured with (docs/validation.md);
                       # the smoothed default (session 19) is not yet measured here
  form: stress
  # (diffuse only; csf ignores it) Cahn-Hilliard mobility M = 0.003 eps^2 / mu_m with eps = h:
  # the code's automatic mobility (the largest the acoustic step allows) dissolves the drop
  # (2D, 12 per diameter: -63 % of its volume over G t = 5; this value: -7 %;
  # docs/validation.md, "Shear drop"); M ~ eps^2 is the sharp-interface scaling.
  mobility: "0.003*h*h/mu_m"
fluid:
  # the drop: centre (LR a / 2, 0), radius a (shape numbers may be expressions of params)
  - shape: {difference: [{all: true}, {circle: {center: ["LR*a/2", 0.0], radius: a}}]}
    phase: matrix                # first block: the walls take its phase
    velocity: ["G*y", 0.0]
  - shape: {circle: {center: ["LR*a/2", 0.0], radius: a}}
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
