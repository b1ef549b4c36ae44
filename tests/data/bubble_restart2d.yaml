# Restart check of the bubble scene's machinery, CI-sized (tests/unit/test_restart.py):
# a 2D pool with air injected through a slot in a water-wetted plate (DI-SPH with a
# contact angle, summation density, an inflow buffer that creates layers every ~60 steps,
# an outlet zone in the headspace) and a rebalance every 10 steps.  Not a physical run:
# the injection speed (2 m/s) is chosen so that layers are created within the test's steps.
name: bubble_restart2d
dim: 2
params:
  rho_l: 1000.0
  g: 9.81
  H: 0.006
  Q: 4.0e-3            # per unit depth [m^2/s]: 2 m/s in the 2 mm slot
domain:
  lo: [0.0, -0.003]
  hi: [0.008, 0.010]
  periodic: [true, false]
resolution:
  dx: 5.0e-4
  h_factor: 1.3
  kernel: wendland_c2
phases:
  water: {rho0: 1000.0, mu: 1.0e-3}
  air: {rho0: 1.0, mu: 1.8e-5}
eos:
  velocity_scale: 0.3
  mach: 0.25
  background_pressure: 150.0
density:
  method: summation
viscosity:
  artificial_alpha: 0.1
interface:
  model: diffuse
  sigma: 0.072
  liquid: water
  contact_angle: 30.0
  width: 3.5e-4
  mobility: 1.0e-6
body_force: [0.0, -9.81]
fluid:
  - shape: {box: {lo: [0.0, 0.0], hi: [0.008, 0.006]}}
    phase: water
    pressure: "rho_l*g*(H - y)"
  - shape: {all: true}
    phase: air
    pressure: "where(y < H, rho_l*g*H, 0.0)"
walls:
  - shape: {difference: [{box: {lo: [-0.01, -0.01], hi: [0.02, 0.0]}},
                         {box: {lo: [0.003, -0.01], hi: [0.005, 0.001]}}]}
inflow:
  - shape: {box: {lo: [0.003, -0.003], hi: [0.005, 0.0]}}
    direction: y+
    phase: air
    flow_rate: Q
    pressure: "rho_l*g*H"
outflow:
  - shape: {box: {lo: [0.0, 0.008], hi: [0.008, 0.010]}}
    direction: y+
    phases: [air]
    flow_rate: Q
parallel:
  axis: 1
  rebalance_every: 10
  imbalance_threshold: 1.0
time:
  end: 1.0
output:
  snapshot_every: 1.0
  fields: [gid, x, v, rho, p, kind, phase, zone, C]
