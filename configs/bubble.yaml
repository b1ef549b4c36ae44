# 3D bubble formation at a submerged orifice (issue 7): air injected at
# Q = 100 cm^3/min = 1.667e-6 m^3/s through a 2 mm orifice in a plate at the
# bottom of a water pool; density ratio 1000, sigma = 0.072 N/m, gravity.
# The 2-core default: 4 particles across the orifice.  Cluster resolution:
# configs/bubble_hires.yaml (jobs/).  The 2D variant: configs/bubble2d.yaml.
#
#   z = 10.5 mm +---------------------------+  outlet zone (air only, 2 mm): withdraws Q
#   z = 8.5 mm  |  air headspace            |
#   z = 7.5 mm  |~~~~~~~~~~~~~~~~~~~~~~~~~~~|  water surface
#               |  water        ( )         |  bubble on the orifice
#   z = 0       |=============| |===========|  plate (walls, 3 layers) with the orifice
#   z = -2 mm   +-------------+-+-----------+  inflow buffer = the orifice's bore (4 layers)
#               x, y periodic: a square array of orifices 9 mm apart;
#               the orifice's axis at x = y = 4.5 mm (between lattice rows:
#               12 lattice points across, 3.0 mm^2 against pi mm^2)
#
# Result (measured, 2 ranks on the shared 2-core machine, after the wetting
# fix of the diffuse stress form, 7925a3c): the bubble grows at Q, keeps a
# gas-like colour and a foot that stops widening at 2.2 mm (orifice 1 mm),
# but has NOT detached by the end time (45 ms, 73 mm^3, past both
# references; numbers below); CSF does not detach either.  Do not read the
# run as a validation of the detachment volume: it shows growth at the right
# rate and the failure mode.  bubble_summary.txt next to this file is the
# summary the default run printed.
#
# Choices and why:
# - periodic sides, 9 mm (2 bubble diameters): as in bubble2d.yaml, side walls
#   give CSF a contact line at the free surface that churns the headspace;
#   9 mm (not wider) for cost.  Water 7.5 mm deep: a detaching bubble is
#   ~4.5 mm across and ~5-6 mm tall.
# - dx = 0.5 mm, h = 1.3 dx, Wendland C2: 4 particles across the orifice,
#   ~9 across a 40 mm^3 bubble; the cost (below) allows no finer spacing on
#   2 cores.
# - eos: velocity_scale 0.3, Mach 0.25: c_water = 1.2 m/s, c_air = 38 m/s;
#   the gas binds the step (acoustic, ~4 us).  The liquid's density varies by
#   ~4 % over the depth (B = 206 Pa against rho g H = 74 Pa): weakly
#   compressible, chosen for cost (Mach 0.2 with a 10 mm pool: 37 min ETA).
# - background pressure 1000 Pa, summation density, artificial viscosity
#   0.1, a 2 ms smooth start of the inflow and the outlet: as in bubble2d.yaml
#   (the recipe of bubble_rest and of the 2D run).
# - interface.model diffuse with contact_angle 30 (angle through the water: a
#   water-wetted plate, docs/model.md, physics/diffuse.py wall_colour; the
#   sign was checked: scripts/sessile_bubble.py, docs/validation.md).
# - width 0.35 mm (0.7 dx; the default is h = 0.65 mm, a third of the bubble's
#   radius at 10 ms) and mobility 1e-6 (1/5 of the acoustic rule's 5-7e-6):
#   with eps = h and M = 5e-6 the gas of the bubble drifted to a liquid-like
#   colour (median C -0.27 at 5 ms, +0.29 at 35 ms: Cahn-Hilliard
#   dissolution of a bubble ~3 eps across, time scale R^3 / (M sigma eps) ~
#   the run); with these two it stays at -0.5 .. -0.73 to 45 ms.  A smaller M
#   also slows the wetting's motion of the contact line (no-slip plate: it
#   moves by Cahn-Hilliard diffusion only).
# - end 45 ms (the 35 ms of the first draft ended before any neck could form;
#   the bubble's top is 1.6 mm below the free surface at 45 ms).
# - the inflow buffer fills the whole bore of the plate up to its top face
#   (z = 0): the injected gas enters the pool with C = -1.  With a free
#   bore of 1 mm above the buffer (first attempt) the wetting bore walls
#   (C = +1) coloured the gas liquid-like: the gas in the bubble had
#   median C = +0.7, i.e. the model saw no bubble.
#
# Attempts (all this geometry and resolution, 2 ranks; bubbles.csv):
# - diffuse, 30 deg, bore of 1 mm above the buffer: 21 mm^3 at 13.5 ms,
#   base radius 1.9 mm on the plate, gas median C = +0.7 (see above); stopped.
# - csf (--set interface.model=csf; neutral walls, no contact-angle model):
#   V = 12.8 / 20.6 / 25.4 mm^3 at 9.5 / 13.5 / 17.5 ms (growth at Q),
#   height 2.5 / 3.33 / 3.22 mm: the bubble stops rising and spreads, base
#   radius on the plate 1.6 / 1.8 / 2.0 mm at 9 / 14 / 18 ms against the
#   orifice's 1 mm: a dome on a widening foot, no neck; stopped at 18 ms.
#   Expected for 90 deg wetting: the line is not pinned, and a quasi-static
#   bubble with a 90 deg contact line leaves only at ~200 mm^3.
# - diffuse, 30 deg, eps = h, M = 5e-6, before the wetting fix (the previous
#   default, 35 ms):
#     t [ms]          5     10    15    20    25    30    35
#     V [mm^3]        5.4   14.4  22.1  30.6  40.0  46.9  56.1
#     height [mm]     1.23  2.20  3.23  4.04  4.52  4.85  5.49
#     foot r [mm]     1.37  1.66  2.02  2.14  2.25  2.47  2.51   (orifice 1.0)
#     gas median C   -0.27 -0.02  0.09  0.17  0.21  0.23  0.29   (gas: -1)
#   growth at Q, past both references while attached; a column on a foot
#   spreading over the plate, narrowest section 1.7 mm (equivalent radius)
#   at z ~ 1.75 mm, not thinning; NO detachment.  Continued to 50 ms
#   (--restart latest --end-time 0.05, 13.4 min): 70 mm^3 at 43.5 ms, 81 mm^3
#   and 7.1 mm tall at 50 ms, its top at the free surface's level; a waist
#   (equivalent radius 1.57 mm at z = 2.75 mm against 2.15 mm in the head and
#   2.8 mm in the foot) but no pinch-off: the bubble reaches the surface
#   before its neck closes.
# - the same two settings after the wetting fix (7925a3c), one rank, to 8 ms:
#   M = 1e-6, eps = h: foot 1.52 / 1.75 mm at 5 / 8 ms, gas median C -0.29 /
#   -0.36; M = 1e-6, eps = 0.35 mm: foot 1.45 / 1.52 mm, C -0.51 / -0.65,
#   1.3 mm taller at 8 ms: the latter is the default.
# - the default (the main command, wetting fix, eps 0.35 mm, M 1e-6, 45 ms):
#     t [ms]          5     10    15    20    25    30    35    40    45
#     V [mm^3]        5.9   14.9  22.4  30.9  41.0  47.5  56.4  64.1  73.1
#     height [mm]     1.25  2.33  3.53  3.94  4.54  4.83  5.40  5.55  5.88
#     foot r [mm]     1.41  1.66  1.91  2.04  2.13  2.21  2.20  2.20  2.18
#     gas median C   -0.50 -0.63 -0.59 -0.60 -0.64 -0.67 -0.68 -0.69 -0.73
#   the foot stops widening at 2.2 mm from 30 ms on (it kept spreading
#   before the fix) and the gas stays gas-coloured, but the bubble is a
#   column 4.5 mm across on that foot, equivalent radius 2.05 mm at z =
#   1.25 mm against 2.29 at z = 0.25 and 2.75 mm at 45 ms: no neck, NO
#   detachment (bubble_summary.txt: "no detachment yet").  39 min 23 s on 2
#   ranks (load average 5-6: the 2 cores shared with other
#   processes), 11,834 steps, 4.0e4 particle-steps/s.
# - the default with a free-slip plate (--set walls.0.slip=free_slip, to 35 ms,
#   session 4, 22.7 min on 2 loaded ranks): 14.4 / 30.3 / 47.0 / 56.0 mm^3 at
#   10 / 20 / 30 / 35 ms, 5.19 mm tall: the same as no-slip to a few per
#   cent; the contact line's mobility is not what holds the bubble.
#
# Why it does not detach here: the contact line is not held at the orifice.
# CSF has no wetting model.  The diffuse wetting now acts (a 2D sessile gas
# bubble on a 30 deg wall closes to 49 deg through the liquid, it stayed at
# 83 before the fix) but slowly: the contact line moves by Cahn-Hilliard
# diffusion on a no-slip plate, over many capillary times (~10 ms each at
# R = 2 mm), against a growth time of 25 ms; at 4 particles across the
# orifice the foot (2.2 mm) is 2 spacings wider than the orifice and the
# retaining line force 2 pi r_foot sigma needs ~100 mm^3 of buoyancy (Tate
# with the foot for the orifice): more than the 7.5 mm pool can hold.  A
# finer spacing (bubble_hires.yaml: 10 across the orifice, eps = 0.26 mm) is
# the remedy; 2 cores cannot afford it in 30 minutes.
#
# Cost (python -m psph check configs/bubble.yaml): 7,844 particles (6,852
# fluid, 992 wall); 11,834 steps to 45 ms, 9.2e7 particle-steps; measured
# 4.0e4 particle-steps/s on 2 ranks with the cores shared (load average
# 5-6): 39 min 23 s for the whole default run (35 ms, the earlier end: 31 min
# 2 s at load 8); 5-7e4 particle-steps/s on ONE rank at load ~3 (the 8 ms
# tests); 8e4 on 2 idle cores (a 300-step test): ~19 min for 45 ms.
# Run it:
#   mpirun -n 2 python -m psph configs/bubble.yaml
#   (outputs in runs/bubble: bubbles.csv, detachments.csv, bubble_summary.txt,
#   bubbles.png, bubble_last.png, snap_*.h5, particles.xdmf)
#   --set interface.model=csf            the CSF model (neutral walls)
#   --set time.end=0.035                 shorter (about 0.9 min of wall time per ms here)
#   --set params.Q=3.333e-6              another flow rate
#
# References (VALIDATION.md): Davidson & Schueler V = 1.378 Q^1.2 g^-0.6 =
# 40.8 mm^3 (d_eq 4.27 mm, V/Q = 24.5 ms); Tate V = pi d_o sigma / (rho g) =
# 46.2 mm^3 (d_o = 2 mm, V/Q = 27.7 ms).
name: bubble
dim: 3
params:
  rho_l: 1000.0
  g: 9.81
  H: 0.0075           # water depth above the plate [m]
  Q: 1.667e-6         # air flow rate [m^3/s] (100 cm^3/min)
  D: 0.002            # orifice diameter [m]
domain:
  lo: [0.0, 0.0, -0.002]
  hi: [0.009, 0.009, 0.0105]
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
  background_pressure: 1000.0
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
  - shape: {box: {lo: [0.0, 0.0, 0.0], hi: [0.009, 0.009, 0.0075]}}
    phase: water
    pressure: "rho_l*g*(H - z)"
  - shape: {all: true}
    phase: air
    pressure: "where(z < H, rho_l*g*H, 0.0)"
walls:
  - shape: {difference: [{box: {lo: [-0.01, -0.01, -0.01], hi: [0.02, 0.02, 0.0]}},
                         {cylinder: {center: [0.0045, 0.0045, 0.0], radius: 0.001, axis: 2, lo: -0.01, hi: 0.001}}]}
inflow:
  - shape: {cylinder: {center: [0.0045, 0.0045, 0.0], radius: 0.001, axis: 2, lo: -0.002, hi: 0.0}}
    direction: z+
    phase: air
    flow_rate: Q
    pressure: "rho_l*g*H"
    ramp_time: 0.002
outflow:
  - shape: {box: {lo: [0.0, 0.0, 0.0085], hi: [0.009, 0.009, 0.0105]}}
    direction: z+
    phases: [air]
    flow_rate: Q
    ramp_time: 0.002
diagnostics:
  bubbles:
    enabled: true
    phase: air
    region: {box: {lo: [0.0, 0.0, 0.0], hi: [0.009, 0.009, 0.007]}}
    orifice: {cylinder: {center: [0.0045, 0.0045, 0.0], radius: 0.00125, axis: 2, lo: 0.0, hi: 0.0005}}
    every: 2.5e-4
time:
  end: 0.045
output:
  snapshot_every: 0.001
  fields: [gid, x, v, rho, p, kind, phase, zone, C]
