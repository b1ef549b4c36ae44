# Test scene for the rank-count comparison: periodic along x (the slab axis),
# walls at the bottom and a moving lid, a vortex and gravity, so that every
# boundary kind and the halo across the periodic seam are exercised.
name: rank_check
dim: 2
params: {U: 0.1}
domain:
  lo: [0.0, 0.0]
  hi: [2.0, 0.5]
  periodic: [true, false]
resolution:
  dx: 0.05
  h_factor: 1.3
phases:
  liquid: {rho0: 1000.0, mu: 1.0}
eos:
  velocity_scale: 0.1
body_force: [0.0, -0.1]
fluid:
  - shape: {all: true}
    phase: liquid
    velocity: ["U*sin(pi*x)*sin(2*pi*y)", "U*cos(pi*x)*sin(2*pi*y)"]
walls:
  - faces: [y-]
  - faces: [y+]
    velocity: [0.05, 0.0]
time:
  end: 100.0
output:
  snapshot_every: 100.0
  fields: [gid, x, v, rho, p, kind]
