# 3D air bubble (d = 5.7 mm, the orifice scene's detached volume) released at
# rest in water in a closed box, periodic in x and y with cell L; the numbers of
# configs/bubble.yaml (dx 0.5 mm, Wendland C2 1.3 dx, DI eps 0.35 mm, M 1e-6,
# p_b 150 Pa, summation density, alpha 0.1).  How much does the 9 mm cell slow it?
name: rise3d
dim: 3
params:
  rho_l: 1000.0
  g: 9.81
  L: 0.009
  xc: "L/2"          # the bubble centre in x and y; at L/2 = 4.5 mm it lies between lattice points
  Htop: 0.016
  zc: 0.0055
  R: 0.00285
domain:
  lo: [0.0, 0.0, -0.0015]
  hi: [L, L, Htop + 0.0015]
  periodic: [true, true, false]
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
  width: 3.5e-4
  mobility: 1.0e-6
body_force: [0.0, 0.0, -9.81]
fluid:
  - shape: {sphere: {center: [xc, xc, zc], radius: R}}
    phase: air
    pressure: "rho_l*g*(Htop - zc) + 2*0.072/R"
  - shape: {all: true}
    phase: water
    pressure: "rho_l*g*(Htop - z)"
walls:
  - shape: {union: [{box: {lo: [-0.01, -0.01, -0.01], hi: [0.03, 0.03, 0.0]}}, {box: {lo: [-0.01, -0.01, Htop], hi: [0.03, 0.03, 0.03]}}]}
diagnostics:
  bubbles:
    enabled: true
    phase: air
    region: {box: {lo: [0.0, 0.0, 0.0], hi: [L, L, Htop]}}
    every: 5.0e-4
time:
  end: 0.02
output:
  snapshot_every: 0.005
  fields: [gid, x, v, rho, p, kind, phase, C]
