# 2D bubble formation at a submerged nozzle (a slot of width D = 2 mm):
# air injected at a constant flow rate into a water pool, density ratio 1000,
# sigma = 0.072 N/m, gravity.  A quick-look variant of issue 7's 3D bubble
# scene; the geometry is a cross-section (per unit depth: volumes are areas,
# the flow rate is in m^2/s).
#
#   y = 17 mm  +------------------------------+  outlet zone (air only): withdraws Q
#              |  air headspace               |
#   y = 10 mm  |~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~|  water surface
#              |  water          _  _         |
#   y = 1 mm   |                | || |        |  nozzle (walls) around the slot
#   y = 0      |================| || |========|  plate (walls)
#   y = -2.5mm +----------------+-++-+--------+  inflow buffer at the slot's bottom
#                                 slot
#   x periodic: a row of nozzles 14 mm apart (no side walls)
#
# Choices (docs/model.md):
# - periodic in x: with side walls the CSF colour gradient at the contact
#   line of the free surface with a wall accelerates the gas there (0.2 m/s
#   in the first step) and the headspace churns;
# - a nozzle, not a plain orifice: CSF ran without a contact angle here (walls
#   left out of the colour sums: neutral wetting; interface.contact_angle is
#   null in this file, and the csf contact angle of session 49 has not been
#   run in this scene), so on a flat plate the gas
#   spreads over the plate (base 5 mm wide at 30 ms in a run without it);
#   the nozzle's rim pins the contact line as a wetted plate's orifice edge
#   would;
# - summation density: with the continuity equation water particles fall
#   through the gas in the slot;
# - background pressure 1000 Pa (> sigma / h = 220 Pa) and artificial
#   viscosity 0.1: with 220 Pa and none the gas in the slot tears apart in
#   the start-up transient;
# - a smooth start of the inflow (ramp_time): an impulsive one rings the gas;
# - Wendland C2: the cubic spline pairs particles under this pressure.
# Gas sound speed = sqrt(1000) x the liquid's (one EOS stiffness B): the gas
# binds the time step (acoustic limit, 0.85 us here).
#
# Measured (interface.model csf, 2 ranks on a busy 2-core machine): 71,358
# steps to t = 0.06 s in 31 min.  The bubble grows on the nozzle's rim into
# a pear (attached area 18 mm^2 at 20 ms, 36 at 37 ms, 49 at 55 ms: 3.3 x the
# quasi-static value), its neck stays about as wide as the slot, and it has
# NOT detached by 60 ms.  Likely causes: neutral wetting (no contact angle
# set: the gas creeps along the walls, the contact line sits at the
# rim's outer edge), a planar 2D neck has no azimuthal curvature to pinch it,
# and the artificial viscosity (about 12 x water's) slows the liquid closing
# in.  Run it: mpirun -n 2 python -m psph configs/bubble2d.yaml
# (--set params.Q=5.0e-4 for another flow rate; --set interface.model=diffuse
# --set interface.contact_angle=30 for the DI-SPH model with a wetted plate;
# --set interface.contact_angle=30 alone gives csf the same plate, not run here).
#
# Reference (2D, quasi-static): buoyancy (rho_l - rho_g) g A against the two
# contact lines' pull 2 sigma gives A = 2 sigma / (drho g) = 14.7 mm^2
# (d_eq = 4.3 mm); at U = Q / D = 0.5 m/s the growth is not quasi-static.
name: bubble2d
dim: 2
params:
  rho_l: 1000.0
  g: 9.81
  H: 0.010            # water depth above the plate [m]
  Hn: 0.001           # height of the nozzle (its mouth) above the plate [m]
  Q: 1.0e-3           # flow rate per unit depth [m^2/s]: U = Q / D = 0.5 m/s in the slot
domain:
  lo: [0.0, -0.0025]  # the slot (tube) is 2.5 mm long below the plate
  hi: [0.014, 0.017]  # 14 mm wide; water 10 mm deep, 7 mm of air above it (the water rises by V / 14 mm
                      # while a bubble grows: the headspace must hold the largest bubble)
  periodic: [true, false]   # a row of slots 14 mm apart: no side walls (see the note below)
resolution:
  dx: 2.5e-4          # 8 particles across the slot, ~17 across the detaching bubble
  h_factor: 1.3
  kernel: wendland_c2 # the cubic spline pairs the particles under p_b (doublets all over the pool)
phases:
  water: {rho0: 1000.0, mu: 1.0e-3}
  air: {rho0: 1.0, mu: 1.8e-5}
eos:
  velocity_scale: 0.3 # liquid speeds around the bubble; c_water = 3 m/s, c_air = 95 m/s
  mach: 0.1
  background_pressure: 1000.0  # > sigma / h (220 Pa): keeps the total pressure of the gas > 0 through the
                                # start-up transients (with 220 Pa the gas in the slot tears apart)
density:
  method: summation  # number density (Hu & Adams 2006): keeps the 1000:1 interface sharp (continuity lets
                     # water particles fall through the gas in the slot)
viscosity:
  artificial_alpha: 0.1   # damps the acoustic ringing of the injected gas
interface:
  model: csf
  sigma: 0.072
  liquid: water
  colour_smoothing: 0  # the sharp colour this scene's figures were measured with (docs/validation.md);
                       # the smoothed default (session 19) is not yet measured here
body_force: [0.0, -9.81]
fluid:
  - shape: {difference: [{box: {lo: [0.0, 0.0], hi: [0.014, 0.010]}},
                         {box: {lo: [0.006, 0.0], hi: [0.008, 0.001]}}]}
    phase: water                 # first block: the walls take its phase
    pressure: "rho_l*g*(H - y)"
  - shape: {all: true}           # the slot, the nozzle and the headspace
    phase: air
    pressure: "where(y < H, rho_l*g*(H - Hn), 0.0)"
walls:
  # the plate (y < 0) with the slot, and a nozzle 1 mm tall around it (3 layers thick)
  - shape: {difference: [{union: [{box: {lo: [-0.01, -0.01], hi: [0.024, 0.0]}},
                                  {box: {lo: [0.00525, -0.01], hi: [0.00875, 0.001]}}]},
                         {box: {lo: [0.006, -0.01], hi: [0.008, 0.0015]}}]}
inflow:
  - shape: {box: {lo: [0.006, -0.0025], hi: [0.008, -0.00125]}}   # 5 layers at the slot's bottom
    direction: y+
    phase: air
    flow_rate: Q
    pressure: "rho_l*g*(H - Hn)" # the hydrostatic head at the nozzle's mouth
    ramp_time: 0.002             # smooth start: an impulsive one rings the gas in the slot
outflow:
  - shape: {box: {lo: [0.0, 0.01575], hi: [0.014, 0.017]}}        # 5 layers at the top
    direction: y+
    phases: [air]
    flow_rate: Q                 # what is injected leaves at the top
    ramp_time: 0.002
diagnostics:
  bubbles:
    enabled: true
    phase: air
    region: {box: {lo: [0.0, 0.001], hi: [0.014, 0.0095]}}  # above the nozzle's mouth, below the surface
    orifice: {box: {lo: [0.00525, 0.001], hi: [0.00875, 0.0015]}}  # just above the mouth and its rim
    every: 2.0e-4
time:
  end: 0.06
output:
  snapshot_every: 0.001
  fields: [gid, x, v, rho, p, kind, phase, zone]
