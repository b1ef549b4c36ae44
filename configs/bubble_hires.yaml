# 3D bubble formation at a submerged orifice, cluster resolution: the scene of
# configs/bubble.yaml (read its header: geometry, choices, measured result)
# with 10 particles across the 2 mm orifice (dx = 0.2 mm, ~22 across a
# detaching bubble), a wider and deeper pool (12 x 12 mm periodic, 15 mm of
# water) so that the detached bubbles rise clear of the next one, a stiffer
# EOS (Mach 0.1 on 0.3 m/s: the liquid's density varies by ~1 %, against ~4 %
# in the 2-core default), and an end time of 0.15 s for several bubbles and
# the bubbling frequency.
#
#   z = 18 mm  +--------------------------------+  outlet zone (air only): withdraws Q
#   z = 17 mm  |  air headspace                 |
#   z = 15 mm  |~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~|  water surface
#              |  water                         |
#   z = 0      |===============| |==============|  plate (walls) with the orifice
#   z = -1 mm  +---------------+-+--------------+  inflow buffer = the orifice's bore (5 layers)
#   x, y periodic: a square array of orifices 12 mm apart
#
# Cost (python -m psph check configs/bubble_hires.yaml): 335,184 particles
# (324,400 fluid), ~2.2e5 steps to 0.15 s, 7.4e10 particle-steps: ~6.4 h on
# 32 cores at 1e5 particle-steps/s per core (two 4-hour jobs).  Not run here
# (no cluster): its result is not known.  Run it with the
# batch scripts (32 ranks), which checkpoint before the time limit and resubmit with
# --restart latest (jobs/README.md):
#   sbatch jobs/slurm.sh                  (PSPH_CONFIG defaults to this file)
#   qsub jobs/pbs.sh
# or by hand: mpirun -n 32 python -m psph configs/bubble_hires.yaml --walltime 3h55m
#             mpirun -n 32 python -m psph configs/bubble_hires.yaml --restart latest
# Session 38 (docs/validation.md): on the 2D contact-line bench the scenes' thin
# profile (eps 0.7 dx) is pinned by the lattice and leaves the contact angle ~25-30
# deg above the set one; the default width here, eps = h = 1.3 dx, removes about a
# third of that (a 2D cap set at 30 deg settles at ~48 deg, not ~58).
# Slabs are cut along z (the longest axis, 19 mm): at most ~33 ranks
# (slab width >= the interaction radius, 0.57 mm); for more ranks set
# parallel.axis or a taller pool.
name: bubble_hires
dim: 3
params:
  rho_l: 1000.0
  g: 9.81
  H: 0.015            # water depth above the plate [m]
  Q: 1.667e-6         # air flow rate [m^3/s] (100 cm^3/min)
domain:
  lo: [0.0, 0.0, -0.001]
  hi: [0.012, 0.012, 0.018]
  periodic: [true, true, false]
resolution:
  dx: 2.0e-4
  h_factor: 1.3
  kernel: wendland_c2
phases:
  water: {rho0: 1000.0, mu: 1.0e-3}
  air: {rho0: 1.0, mu: 1.8e-5}
eos:
  velocity_scale: 0.3
  mach: 0.1
  background_pressure: 200.0   # > sigma/(2 eps) = 138 Pa, the interface dip; 1000 Pa holds a bubble (bubble.yaml header, session 5); not run at 200
density:
  method: summation
viscosity:
  artificial_alpha: 0.1
interface:
  model: diffuse
  sigma: 0.072
  liquid: water
  contact_angle: 30.0
body_force: [0.0, 0.0, -9.81]
fluid:
  - shape: {box: {lo: [0.0, 0.0, 0.0], hi: [0.012, 0.012, 0.015]}}
    phase: water
    pressure: "rho_l*g*(H - z)"
  - shape: {all: true}
    phase: air
    pressure: "where(z < H, rho_l*g*H, 0.0)"
walls:
  - shape: {difference: [{box: {lo: [-0.01, -0.01, -0.01], hi: [0.022, 0.022, 0.0]}},
                         {cylinder: {center: [0.006, 0.006, 0.0], radius: 0.001, axis: 2, lo: -0.01, hi: 0.001}}]}
inflow:
  - shape: {cylinder: {center: [0.006, 0.006, 0.0], radius: 0.001, axis: 2, lo: -0.001, hi: 0.0}}
    direction: z+
    phase: air
    flow_rate: Q
    pressure: "rho_l*g*H"
    ramp_time: 0.002
outflow:
  - shape: {box: {lo: [0.0, 0.0, 0.017], hi: [0.012, 0.012, 0.018]}}
    direction: z+
    phases: [air]
    flow_rate: Q
    ramp_time: 0.002
diagnostics:
  bubbles:
    enabled: true
    phase: air
    region: {box: {lo: [0.0, 0.0, 0.0], hi: [0.012, 0.012, 0.0145]}}
    orifice: {cylinder: {center: [0.006, 0.006, 0.0], radius: 0.0011, axis: 2, lo: 0.0, hi: 0.0003}}
    every: 2.5e-4
    min_detached_volume: 5.0e-9   # as bubble.yaml: start-up pinch-offs and neck remnants are shed, not bubbles
    min_separation_time: 1.0e-3   # as bubble.yaml: a pinch-off stays apart; a flicker at the neck does not
time:
  end: 0.15
output:
  snapshot_every: 0.002
  fields: [gid, x, v, rho, p, kind, phase, zone, C]
  checkpoint_every_seconds: 1800.0
