# Plane Couette start-up: the top wall moves at V0 = 2.5e-5 m/s (Re = 0.025).
name: couette
dim: 2
domain:
  lo: [0.0, 0.0]
  hi: [2.0e-4, 1.0e-3]
  periodic: [true, false]
resolution:
  dx: 2.5e-5                 # 40 particles across the gap
  h_factor: 2.0
  kernel: wendland_c2
phases:
  water: {rho0: 1000.0, mu: 1.0e-3}
eos:
  velocity_scale: 2.5e-5
fluid:
  - shape: {all: true}
    phase: water
walls:
  - faces: [y-]
  - faces: [y+]
    velocity: [2.5e-5, 0.0]
time:
  end: 1.0
output:
  snapshot_every: 0.1
