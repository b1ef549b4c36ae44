# 3D air bubble set on the orifice of configs/bubble.yaml with NO inflow: does the
# model hold a bubble that has no static shape, and how long does its neck take?
# The scene's numbers (dx 0.5 mm, Wendland C2 1.3 dx, DI eps 0.35 mm, M 1e-6,
# contact angle 30, p_b 150 Pa, summation density, alpha 0.1, the 9 mm periodic
# cell, the 2 mm orifice between lattice rows); the pool is closed by a wall at
# Htop instead of the scene's free surface and outlet, and the bore (2 mm deep) is
# closed at its bottom: its gas is the bubble's, at rest.
#
# The gas starts as a sphere of radius R whose cut with the plate is the orifice's
# rim (centre zc = sqrt(R^2 - (D/2)^2) above the plate) plus the bore.  V0 is the
# sphere's volume above the plate; R for a V0 (bisection, D = 2 mm):
#   V0 [mm^3]   25       35       50       70       95
#   R  [mm]     1.8255   2.0373   2.2910   2.5606   2.8335
# Young-Laplace (scripts/pinned_bubble_limit.py): a bubble pinned at the 1 mm rim
# has a static shape up to V_max = 35.0 mm^3 (0.76 x Tate's 46.2); on a 2.15 mm foot
# (the scene's, docs/validation.md) up to 79.1 mm^3.
#
#   mpirun -n 2 python -m psph scripts/pinned_bubble3d.yaml --set params.R=0.002291 \
#       --out runs/pinned/v50
#   (--set interface.wall_stress=mirror: the foot held at the rim, sessions 32-33)
# bubbles.csv has the attached volume, its foot radius and the detachments.
#
# Session 35 (2 ranks, docs/validation.md "Session 35"): V0 = 50 mm^3 with mirror
# pinches off at 20.5 ms (51.1 mm^3); with the default wall stress its foot
# spreads to 1.86 mm and it leaves at 39.0 ms; CSF spreads to 2.3 mm, lifts, no
# detachment by 30 ms; V0 = 25 mm^3 with mirror (below V_max) is not held
# still: 6.35 mm tall at 50 ms against a static 3.95 mm.  ~13-15 min per 30 ms.
# Session 36 (1 rank each): p_b 110 Pa or eos.transport_velocity move the 50 mm^3
# pinch-off by -0.5 / +0.5 ms; 20 mm^3 creeps like 25 mm^3; with g = 0
# (--set params.g=0.0 --set "body_force=[0.0,0.0,0.0]") the 25 mm^3 bubble
# spreads from the rim to a ~2.1 mm foot at contact_angle 30 (0 the same, 90
# further), where it should stay at the rim; at dx 0.375 mm (and 100:1,
# --set phases.air.rho0=10.0, 3 x the step) the 25 mm^3 bubble stays within
# 0.2 mm of its static height to 35 ms: the creep is mostly the resolution's.
# Session 37: with g = 0 at dx 0.375 mm (100:1) the bubble spreads from the rim
# to a ~1.9 mm foot as at 0.5 mm; the 2D bench scripts/pinned_bubble2d.yaml.
name: pinned3d
dim: 3
params:
  rho_l: 1000.0
  g: 9.81
  sigma: 0.072
  W: 0.009
  xo: "W/2"
  D: 0.002
  Htop: 0.012
  R: 0.002291          # V0 = 50 mm^3 (table above)
  zc: "sqrt(R*R - D*D/4)"
domain:
  lo: [0.0, 0.0, -0.0035]
  hi: [W, W, Htop + 0.0015]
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
  sigma: sigma
  liquid: water
  contact_angle: 30.0
  width: 3.5e-4
  mobility: 1.0e-6
body_force: [0.0, 0.0, -9.81]
fluid:
  - shape: {union: [{difference: [{sphere: {center: [xo, xo, zc], radius: R}},
                                  {box: {lo: [-0.01, -0.01, -0.01], hi: [0.03, 0.03, 0.0]}}]},
                    {cylinder: {center: [xo, xo, 0.0], radius: "D/2", axis: 2, lo: -0.002, hi: 0.0}}]}
    phase: air
    pressure: "rho_l*g*Htop + 2*sigma/R"
  - shape: {all: true}
    phase: water
    pressure: "rho_l*g*(Htop - z)"
walls:
  - shape: {union: [{difference: [{box: {lo: [-0.01, -0.01, -0.01], hi: [0.03, 0.03, 0.0]}},
                                  {cylinder: {center: [xo, xo, 0.0], radius: "D/2", axis: 2, lo: -0.002, hi: 0.001}}]},
                    {box: {lo: [-0.01, -0.01, Htop], hi: [0.03, 0.03, 0.03]}}]}
diagnostics:
  bubbles:
    enabled: true
    phase: air
    region: {box: {lo: [0.0, 0.0, 0.0], hi: [W, W, Htop]}}
    orifice: {cylinder: {center: [xo, xo, 0.0], radius: "D/2 + 2.5e-4", axis: 2, lo: 0.0, hi: 0.0005}}
    every: 2.5e-4
    min_detached_volume: 5.0e-9
    min_separation_time: 1.0e-3
time:
  end: 0.03
output:
  snapshot_every: 0.002
  fields: [gid, x, v, rho, p, kind, phase, C]
