# configs/bubble.yaml (the scene, its every number) started with a gas bubble of
# V0 = 50 mm^3 already on the orifice: the sphere of radius R whose cut with the
# plate is the rim, as in scripts/pinned_bubble3d.yaml.  With the scene's inflow
# (Q = 100 cm^3/min) the gas goes on flowing up through the neck; with
# --set params.Q=1.667e-8 (1 cm^3/min: the bore's gas nearly at rest) it does not.
# The two against each other say whether the inflow holds the neck open.
#
#   mpirun -n 2 python -m psph scripts/pinned_bubble3d_fed.yaml --set interface.wall_stress=mirror \
#       --out runs/pinned/fed_v50
# The top is at 18 mm (the scene's longer-run top) so that the pool, risen by the
# bubble's volume, stays out of the outlet zone.
name: pinned_fed
dim: 3
params:
  rho_l: 1000.0
  g: 9.81
  H: 0.012            # water depth above the plate [m]
  Q: 1.667e-6         # air flow rate [m^3/s] (100 cm^3/min)
  D: 0.002            # orifice diameter [m]: the bore, the inflow buffer and the monitor's orifice use D/2
  top: 0.018          # top of the domain [m]; the gas outlet zone is its last 2 mm (the scene's 15 mm
                      # top lets the risen pool into the outlet zone in longer runs; session 27)
  W: 0.009            # periodic cell width in x and y [m], as the scene's (configs/bubble.yaml on its confinement)
  xo: "W/2"
  R: 0.002291         # the starting bubble: V0 = 50 mm^3 above the plate (scripts/pinned_bubble3d.yaml's table)
  zc: "sqrt(R*R - D*D/4)"           # the orifice's axis (x = y = xo): keep it between lattice rows, a whole multiple
                      # of dx (4.5 mm = 9 dx at W = 9 mm; W/2 = 6.75 mm at 13.5 mm sits on a row: use 6.5)
domain:
  lo: [0.0, 0.0, -0.002]
  hi: [W, W, top]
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
  background_pressure: 150.0   # > sigma/(2 eps) = 103 Pa, the interface's pressure dip; 1000 Pa holds the bubble (header)
density:
  method: summation
viscosity:
  artificial_alpha: 0.1
interface:
  model: diffuse
  sigma: 0.072
  liquid: water
  contact_angle: 30.0
  width: 3.5e-4       # eps = 0.7 dx (not h = 0.65 mm): a sharper colour in a bubble ~3 h across (header)
  mobility: 1.0e-6    # 1/5 of the acoustic rule's: slows the dissolution of the small bubble (header)
body_force: [0.0, 0.0, -9.81]
fluid:
  - shape: {difference: [{sphere: {center: [xo, xo, zc], radius: R}},
                         {box: {lo: [-0.01, -0.01, -0.01], hi: [0.03, 0.03, 0.0]}}]}
    phase: air
    pressure: "rho_l*g*H + 2*0.072/R"
  - shape: {box: {lo: [0.0, 0.0, 0.0], hi: [W, W, H]}}
    phase: water
    pressure: "rho_l*g*(H - z)"
  - shape: {all: true}
    phase: air
    pressure: "where(z < H, rho_l*g*H, 0.0)"
walls:
  - shape: {difference: [{box: {lo: [-0.01, -0.01, -0.01], hi: [W + 0.01, W + 0.01, 0.0]}},
                         {cylinder: {center: [xo, xo, 0.0], radius: "D/2", axis: 2, lo: -0.01, hi: 0.001}}]}
inflow:
  - shape: {cylinder: {center: [xo, xo, 0.0], radius: "D/2", axis: 2, lo: -0.002, hi: 0.0}}
    direction: z+
    phase: air
    flow_rate: Q
    pressure: "rho_l*g*H"
    ramp_time: 0.002
outflow:
  - shape: {box: {lo: [0.0, 0.0, "top - 0.002"], hi: [W, W, top]}}
    direction: z+
    phases: [air]
    flow_rate: Q
    ramp_time: 0.002
diagnostics:
  bubbles:
    enabled: true
    phase: air
    region: {box: {lo: [0.0, 0.0, 0.0], hi: [W, W, 0.0115]}}
    orifice: {cylinder: {center: [xo, xo, 0.0], radius: "D/2 + 2.5e-4", axis: 2, lo: 0.0, hi: 0.0005}}
    every: 2.5e-4
    min_detached_volume: 5.0e-9   # 5 mm^3: at Q = 50 cm^3/min a start-up pinch-off of 1.9 mm^3 (potential form, session 9)
    min_separation_time: 1.0e-3   # a pinch-off stays apart (3.25 ms here); the potential form's neck flickers for 0.25-0.5 ms
time:
  end: 0.04           # the first bubble detaches at ~64 ms (header; 56.6 ms before session 18's tension calibration)
output:
  snapshot_every: 0.001
  fields: [gid, x, v, rho, p, kind, phase, zone, C]
