# 2D analogue of scripts/pinned_bubble3d.yaml, without gravity: does the model hold a
# contact line at a sharp edge (the slot's rim), and does that change with the
# resolution?  A gas disc of radius R is cut by the plate at the rim of a 2 mm slot
# (centre yc = sqrt(R^2 - (D/2)^2) above the plate) plus the slot's bore (2 mm deep,
# closed at its bottom); no inflow, a closed pool, g = 0.  With contact_angle 30
# (through the water) and R = 1.8255 mm the cap meets the plate at 33 deg through the
# water: it should stay on the rim (Gibbs' pinning at an edge), not spread.
#
# The scene's DI numbers at dx 0.5 mm (Wendland C2 1.3 dx, eps 0.7 dx, M 1e-6,
# p_b 150 Pa, summation density, alpha 0.1, contact angle 30); finer runs scale
# eps with dx, M with dx^2 and p_b with 1/dx (as session 31 refined the scene):
#   dx 2.5e-4:  --set resolution.dx=2.5e-4 --set interface.width=1.75e-4 \
#               --set interface.mobility=2.5e-7 --set eos.background_pressure=300.0
#   dx 1.25e-4: --set resolution.dx=1.25e-4 --set interface.width=8.75e-5 \
#               --set interface.mobility=6.25e-8 --set eos.background_pressure=600.0
# The gas is at 100:1 (rho 10) for a 3 x longer step (session 36: the 3D creep is
# the same at 100:1 as at 1000:1).  bubbles.csv's attached_foot_radius is the
# gas's half-width along the plate (the rim at 1 mm).  Session 37, docs/validation.md.
#
#   python -m psph scripts/pinned_bubble2d.yaml --out runs/pinned2d/dx5
name: pinned2d
dim: 2
params:
  rho_l: 1000.0
  sigma: 0.072
  W: 0.009
  xo: "W/2"
  D: 0.002
  Htop: 0.008
  R: 0.0018255
  yc: "sqrt(R*R - D*D/4)"
domain:
  lo: [0.0, -0.0035]
  hi: [W, Htop + 0.0015]
  periodic: [true, false]
resolution:
  dx: 5.0e-4
  h_factor: 1.3
  kernel: wendland_c2
phases:
  water: {rho0: 1000.0, mu: 1.0e-3}
  air: {rho0: 10.0, mu: 1.8e-5}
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
  sigma: sigma
  liquid: water
  contact_angle: 30.0
  width: 3.5e-4
  mobility: 1.0e-6
  wall_stress: mirror
fluid:
  - shape: {union: [{difference: [{circle: {center: [xo, yc], radius: R}},
                                  {box: {lo: [-0.01, -0.01], hi: [0.03, 0.0]}}]},
                    {box: {lo: ["xo - D/2", -0.002], hi: ["xo + D/2", 0.0]}}]}
    phase: air
    pressure: "sigma/R"
  - shape: {all: true}
    phase: water
    pressure: 0.0
walls:
  - shape: {union: [{difference: [{box: {lo: [-0.01, -0.01], hi: [0.03, 0.0]}},
                                  {box: {lo: ["xo - D/2", -0.002], hi: ["xo + D/2", 0.001]}}]},
                    {box: {lo: [-0.01, Htop], hi: [0.03, 0.03]}}]}
diagnostics:
  bubbles:
    enabled: true
    phase: air
    region: {box: {lo: [0.0, 0.0], hi: [W, Htop]}}
    orifice: {box: {lo: ["xo - D/2 - 2.5e-4", 0.0], hi: ["xo + D/2 + 2.5e-4", 0.0005]}}
    every: 2.5e-4
time:
  end: 0.025
output:
  snapshot_every: 0.005
  fields: [gid, x, v, rho, p, kind, phase, C]
