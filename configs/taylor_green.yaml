# Taylor-Green vortex, periodic unit square, Re = U L / nu = 100.
# max|u| decays as exp(-8 pi^2 t / Re).
name: taylor_green
dim: 2
params: {U: 1.0}
domain:
  lo: [0.0, 0.0]
  hi: [1.0, 1.0]
  periodic: [true, true]
resolution:
  dx: 0.02                   # 50 x 50 particles
  h_factor: 1.3
phases:
  fluid: {rho0: 1.0, mu: 0.01}
eos:
  sound_speed: 10.0
fluid:
  - shape: {all: true}
    phase: fluid
    velocity: ["-U*cos(2*pi*x)*sin(2*pi*y)", "U*sin(2*pi*x)*cos(2*pi*y)"]
    pressure: "-0.25*U*U*(cos(4*pi*x) + cos(4*pi*y))"
time:
  end: 1.0
output:
  snapshot_every: 0.1
