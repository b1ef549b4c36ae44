# 2D gas half-disc (R = 2.5 mm, 9.8 mm^2 above the wall) on a flat wall, no slot, g = 0:
# the contact angle the DI model settles at against the set one, with the orifice
# scenes' numbers (scripts/pinned_bubble2d.yaml: Wendland C2 1.3 dx, eps 0.7 dx,
# mirror wall stress, gas at 100:1).  It starts at 90 deg; contact_angle 30 must bead
# the gas up to 30 deg through the water, 150 spreads it into a film across the 9 mm
# periodic cell (a 150 deg cap of this area is 10.5 mm wide).  Session 37,
# docs/validation.md; measure with scripts/contact_angle_2d.py.
#
#   python -m psph scripts/sessile_bubble2d.yaml --set resolution.dx=2.5e-4 \
#       --set interface.width=1.75e-4 --set interface.mobility=2.5e-7 \
#       --set eos.background_pressure=300.0 --set time.end=0.075 --out runs/sessile2d/m30
#
# The CSF contact angle (session 49, docs/validation.md "Session 49"): --set interface.model=csf
# [--set interface.form=curvature --set interface.zero_net_force=false]; its table there is at
# equal densities (--set phases.air.rho0=1000.0 --set phases.air.mu=1.0e-3) with
# --set resolution.dx=2.5e-4 --set eos.background_pressure=300.0 --set time.end=0.1
# (20 s a run): 60 / 90 / 120 / 150 deg settle at 64 / 90 / 125 / 165 (stress form) and
# 59 / 85 / 113 / 158 (curvature form); a set 30 is not reached at this spacing.
name: sessile2d
dim: 2
params:
  rho_l: 1000.0
  sigma: 0.072
  W: 0.009
  xo: "W/2"
  D: 0.002
  Htop: 0.008
  R: 0.0025
  yc: 0.0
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
  - shape: {circle: {center: [xo, yc], radius: R}}
    phase: air
    pressure: "sigma/R"
  - shape: {all: true}
    phase: water
    pressure: 0.0
walls:
  - shape: {union: [{box: {lo: [-0.01, -0.01], hi: [0.03, 0.0]}}, {box: {lo: [-0.01, Htop], hi: [0.03, 0.03]}}]}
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
