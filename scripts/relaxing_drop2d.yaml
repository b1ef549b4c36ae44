# 2D drop relaxing at rest from an ellipse, fully periodic square box of side
# L a (no walls): the 2D twin of scripts/relaxing_drop.yaml, cheap enough for
# N = 20-40 particles per diameter, where the 3D test stops at N = 14.
# In 2D Stokes flow a mode-n shape perturbation of a circle of radius a decays
# at the rate n sigma / (2 mu a (1 + lam)) (mu the matrix's viscosity, lam the
# ratio; derived by the stream-function solution, docs/validation.md "Session
# 42"), so the ellipse's D = (L - B)/(L + B) (n = 2) decays with
# tau = mu a (1 + lam) / sigma: 2 mu a / sigma = 0.2 at lam = 1.
# The periodic images change that by a few per cent at L = 8 (measured with
# L = 12 beside it).
#
# The drop starts as x'^2/A^2 + y'^2/B^2 < 1 about the box's centre (4, 4),
# A B = 1 (a's area), D0 = (A - B)/(A + B) = 0.1: A = 1.105542, B = 0.904534.
# A box of another side needs the two shapes --set again with its centre.
# The centre sits between lattice rows for every N with L a / dx even.
# Oh2 = rho sigma a / mu^2 (Stokes needs Oh2 << 1); sigma = 10, mu = 1, a = 1.
#
#   python -m psph scripts/relaxing_drop2d.yaml --set params.N=40 --out runs/relax2d/n40
#   python scripts/relaxing_drop_fit.py runs/relax2d/n40
name: relaxing_drop2d
dim: 2
params:
  Oh2: 0.1             # rho sigma a / mu^2
  lam: 1.0
  a: 1.0
  mu_m: 1.0
  sigma: 10.0
  N: 20
  L: 8.0
  hf: 1.8
  rho: "Oh2*mu_m*mu_m/(sigma*a)"
  mu_d: "lam*mu_m"
  dx: "2*a/N"
  h: "hf*dx"
  c0: "2*maximum(mu_m, mu_d)/(rho*h)"
  tau: "mu_m*a*(1 + lam)/sigma"
domain:
  lo: [0.0, 0.0]
  hi: ["L*a", "L*a"]
  periodic: [true, true]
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
  - shape: {difference: [{all: true}, {where: "1 - ((x - 4)/1.105542)**2 - ((y - 4)/0.904534)**2"}]}
    phase: matrix
    velocity: [0.0, 0.0]
  - shape: {where: "1 - ((x - 4)/1.105542)**2 - ((y - 4)/0.904534)**2"}
    phase: drop
    velocity: [0.0, 0.0]
diagnostics:
  drop:
    enabled: true
    phase: drop
    every: 0.005
    flow_axis: 0
    gradient_axis: 1
time:
  end: 0.5
output:
  snapshot_every: 0.1
  fields: [gid, x, v, rho, p, kind, phase, C]
  checkpoint_every_seconds: 300.0
