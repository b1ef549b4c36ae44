# Taylor-Green vortex, periodic unit square, Re = U L / nu = 100.
# max|u| decays as exp(-8 pi^2 t / Re). The validated setup (docs/validation.md):
# continuity density with delta-SPH diffusion, particle shifting, Wendland C2 at h = 2 dx.
name: taylor_green
dim: 2
params: {U: 1.0}
domain:
  lo: [0.0, 0.0]
  hi: [1.0, 1.0]
  periodic: [true, true]
resolution:
  dx: 0.02                   # 50 x 50 particles
  h_factor: 2.0
  kernel: wendland_c2
phases:
  fluid: {rho0: 1.0, mu: 0.01}
eos:
  sound_speed: 10.0
density: {method: continuity, diffusion: 0.1}
shifting: {enabled: true, coefficient: 6.0}
fluid:
  - shape: {all: true}
    phase: fluid
    velocity: ["-U*cos(2*pi*x)*sin(2*pi*y)", "U*sin(2*pi*x)*cos(2*pi*y)"]
    pressure: "-0.25*U*U*(cos(4*pi*x) + cos(4*pi*y))"
time:
  end: 1.0
output:
  snapshot_every: 0.1
