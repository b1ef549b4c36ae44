# 2D air bubble (d = 4 mm) released in water at rest in a closed box, the
# recipe of configs/bubble2d.yaml (density ratio 1000, sigma 0.072 N/m,
# summation density, Mach 0.25 on 0.3 m/s, artificial viscosity 0.1).
# A buoyancy check of the scene recipe: how fast does a bubble leave?
# scripts/rising_bubble.py runs it for several background pressures
# (docs/validation.md, "Bubble at an orifice", "Why the bubbles stay").
name: rise2d
dim: 2
params:
  rho_l: 1000.0
  g: 9.81
  Htop: 0.020
domain:
  lo: [0.0, -0.00075]
  hi: [0.010, 0.02075]
  periodic: [true, false]
resolution:
  dx: 2.5e-4
  h_factor: 1.3
  kernel: wendland_c2
phases:
  water: {rho0: 1000.0, mu: 1.0e-3}
  air: {rho0: 1.0, mu: 1.8e-5}
eos:
  velocity_scale: 0.3
  mach: 0.25
  background_pressure: 1000.0
density:
  method: summation
viscosity:
  artificial_alpha: 0.1
interface:
  model: diffuse
  sigma: 0.072
  liquid: water
body_force: [0.0, -9.81]
fluid:
  - shape: {sphere: {center: [0.005, 0.005], radius: 0.002}}
    phase: air
    pressure: "rho_l*g*(Htop - 0.005) + 0.072/0.002"
  - shape: {all: true}
    phase: water
    pressure: "rho_l*g*(Htop - y)"
walls:
  - shape: {union: [{box: {lo: [-0.01, -0.01], hi: [0.02, 0.0]}}, {box: {lo: [-0.01, 0.020], hi: [0.02, 0.03]}}]}
diagnostics:
  bubbles:
    enabled: true
    phase: air
    region: {box: {lo: [0.0, 0.0], hi: [0.010, 0.020]}}
    every: 5.0e-4
time:
  end: 0.04
output:
  snapshot_every: 0.005
  fields: [gid, x, v, rho, p, kind, phase, C]
