# 3D drop relaxing at rest from a prolate spheroid in a fully periodic cube of
# side L a (no walls): the variant of scripts/relaxing_drop.yaml whose box
# effect is known exactly.  For lam = 1 the linear Stokes problem is a uniform
# fluid with a surface force, so its periodic solution is a Fourier sum: the
# n = 2 normal velocity at the drop is 0.8367 (L = 4) and 0.9501 (L = 6) of the
# unbounded one (docs/validation.md "Session 42"; scripts/periodic_stokes_mode2.py),
# i.e. tau_box = 1.195 tau at L = 4, the side used here (N = 20 is 64,000
# particles).  The spheroid about the cube's centre (2, 2, 2), D0 = 0.1: A =
# 1.14314, B = 0.93530 (a box of another side needs the shapes --set again).
# The centre lies between lattice planes for every N.  Quintic spline, 1.8 dx.
#
#   mpirun -n 2 python -m psph scripts/relaxing_drop_cube.yaml --set params.N=14 --out runs/relax/cube14
#   python scripts/relaxing_drop_fit.py runs/relax/cube14
name: relaxing_drop_cube
dim: 3
params:
  Oh2: 0.1             # rho sigma a / mu^2
  lam: 1.0
  a: 1.0
  mu_m: 1.0
  sigma: 10.0
  N: 10
  L: 4.0
  hf: 1.8
  rho: "Oh2*mu_m*mu_m/(sigma*a)"
  mu_d: "lam*mu_m"
  dx: "2*a/N"
  h: "hf*dx"
  c0: "2*maximum(mu_m, mu_d)/(rho*h)"
  tau: "(mu_m*a/sigma)*(2*lam + 3)*(19*lam + 16)/(40*(1 + lam))"
domain:
  lo: [0.0, 0.0, 0.0]
  hi: ["L*a", "L*a", "L*a"]
  periodic: [true, true, true]
resolution:
  dx: dx
  h_factor: hf
  kernel: quintic_spline
phases:
  matrix: {rho0: rho, mu: mu_m}
  drop: {rho0: rho, mu: mu_d}
eos:
  sound_speed: c0
  background_pressure: "0.5*sigma/h"
interface:
  model: csf
  sigma: sigma
  liquid: drop
  colour_smoothing: 0
  form: stress
fluid:
  - shape: {difference: [{all: true}, {where: "1 - ((x - 2)/1.14314)**2 - ((y - 2)/0.93530)**2 - ((z - 2)/0.93530)**2"}]}
    phase: matrix
    velocity: [0.0, 0.0, 0.0]
  - shape: {where: "1 - ((x - 2)/1.14314)**2 - ((y - 2)/0.93530)**2 - ((z - 2)/0.93530)**2"}
    phase: drop
    velocity: [0.0, 0.0, 0.0]
diagnostics:
  drop:
    enabled: true
    phase: drop
    every: 0.005
    flow_axis: 0
    gradient_axis: 1
time:
  end: 0.25
output:
  snapshot_every: 0.1
  fields: [gid, x, v, rho, p, kind, phase, C]
  checkpoint_every_seconds: 300.0
