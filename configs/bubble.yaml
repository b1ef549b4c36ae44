# 3D bubble formation at a submerged orifice (issue 7): air injected at
# Q = 100 cm^3/min = 1.667e-6 m^3/s through a 2 mm orifice in a plate at the
# bottom of a water pool; density ratio 1000, sigma = 0.072 N/m, gravity.
# The 2-core default: 4 particles across the orifice.  Cluster resolution:
# configs/bubble_hires.yaml (jobs/).  The 2D variant: configs/bubble2d.yaml.
#
#   z = 15 mm   +---------------------------+  outlet zone (air only, 2 mm): withdraws Q
#   z = 13 mm   |  air headspace            |
#   z = 12 mm   |~~~~~~~~~~~~~~~~~~~~~~~~~~~|  water surface
#               |  water        ( )         |  bubble on the orifice
#   z = 0       |=============| |===========|  plate (walls, 3 layers) with the orifice
#   z = -2 mm   +-------------+-+-----------+  inflow buffer = the orifice's bore (4 layers)
#               x, y periodic: a square array of orifices W = 9 mm apart;
#               the orifice's axis at x = y = xo = 4.5 mm (between lattice rows:
#               12 lattice points across, 3.0 mm^2 against pi mm^2)
#
# Result (session 18, the default since: the Korteweg stress calibrated to
# the discrete tension, docs/model.md DI departure 8; at eps = 0.7 dx with
# Wendland C2 at 1.3 dx the uncorrected stress carried 0.761 sigma): the
# first bubble grows at Q on the same foot (median radius 2.15 mm) and
# DETACHES at t = 63.75-64.0 ms with V = 95.4 mm^3 (d_eq 5.67 mm): 2.34 x
# Davidson-Schueler, 2.07 x Tate, OUTSIDE the band; 17,792 steps to 68 ms,
# 24 min 43 s on 2 ranks (1,463 s in the time loop), the machine otherwise
# idle (docs/validation.md, "Session 18", also for two realisations at
# 63.4 and 64.9 ms, 97.7 and 98.6 mm^3, before the mixture viscosity took
# the bulk colour's shift off).  Everything below down
# to "Cost" was measured with the uncorrected stress (0.76 sigma):
#
# Result (session 5, measured; docs/validation.md "Bubble at an orifice"):
# the first bubble grows at Q on a foot ~2.2 mm in radius (the orifice's is
# 1 mm: the contact line is not held at the rim, at 4 particles per orifice
# nor at 6 (dx = 1/3 mm, session 8: a foot 8 % smaller at 28 ms)),
# forms a neck at the orifice from ~50 ms and DETACHES at t = 56.5-56.75 ms
# with V = 91.3 mm^3 (d_eq 5.59 mm): 2.24 x Davidson-Schueler (40.8 mm^3)
# and 1.98 x Tate (46.2 mm^3) for the 2 mm orifice, i.e. OUTSIDE the band of
# the correlations; Tate's balance with the foot's diameter (4.4 mm) instead
# of the orifice's gives 101 mm^3, 10 % above the measured volume: the
# detached volume looked set by the foot, not the orifice (session 9 rerun,
# the same detachment: the foot's median while the bubble grew 1.92 mm,
# Tate with it 88.7 mm^3); but held at the rim (interface.wall_stress=mirror,
# sessions 32-33) the bubble detaches as large, 86.5 and 94.7 mm^3, so the
# foot is not what sets it.  The second bubble
# grows from the remainder; a frequency needs two detachments, not in the
# default end time (with the current defaults: 14.2 Hz, the "--set time.end=0.15"
# line under "Run it"; older:) session 13 ran on to 0.14 s (1 rank, 6,258 s): pinch-offs
# at 57.75 and 117.5 ms, 16.7 Hz (Davidson-Schueler's Q/V 40.9 Hz, Tate's
# 36.1: outside the band, as the volumes twice theirs imply), and each
# pinched-off bubble, rising at only ~0.1 m/s, is caught by the next gas
# within 4 ms and separates again 10-14 ms later with 108-116 mm^3
# (docs/validation.md, "Session 13").  bubble_summary.txt next to this file
# is the summary the default run printed.
#
# Session 9 (docs/validation.md "Bubble at an orifice", "Session 9"):
# --set interface.form=potential (-C grad phi, paper Eq. 18) HOLDS THE
# CONTACT LINE AT THE RIM (foot 1.2 mm against ~2 mm; the stress form's
# gas next to the orifice moves at 2-10 m/s rms in the first 10 ms, the
# potential form's at 0.3-2) but the neck then does not pinch off by 62 ms:
# from 41 ms (p_b 50 Pa) the gas at the orifice loses contact with the
# bubble for 0.25-0.5 ms at a time and is joined again by the next inflow
# layer; the bubble goes on growing through its neck (99 mm^3 at 60 ms).
# So the default stays the stress form, which detaches.  The monitor now
# counts a detachment only after the piece has stayed apart 1 ms
# (min_separation_time; the stress form's bubble stays apart 3.25 ms).
#
# Choices and why:
# - periodic sides, 9 mm (2 bubble diameters): as in bubble2d.yaml, side walls
#   give CSF a contact line at the free surface that churns the headspace.
# - water 12 mm deep (7.5 mm until session 5): the bubble on its 2.2 mm foot
#   leaves at ~90 mm^3, ~6 mm across and ~8 mm tall on its neck; in the
#   7.5 mm pool its top reached the surface first.
# - background pressure 150 Pa (1000 Pa until session 5): a 2D bubble
#   released at rest with the same recipe (scripts/rising_bubble.py) rises
#   0.43 mm in 20 ms at 1000 Pa and stops, 1.05 mm at 50 Pa; p_b acts as a
#   friction against the weak buoyancy stress (rho g R ~ 20 Pa).  150 Pa
#   keeps the absolute pressure positive across the interface's pressure dip
#   (~sigma / (2 eps) = 103 Pa).  With 1000 Pa and the 7.5 mm pool the
#   bubble stood as a column (73 mm^3 at 45 ms); with 150 Pa in that pool a
#   dome (72 mm^3 at 45 ms); neither detached.  In this 12 mm pool at
#   1000 Pa the bubble grows as fast but does not lift (centroid 3.1 mm,
#   102 mm^3 at 62 ms, no neck): both changes are needed.
# - dx = 0.5 mm, h = 1.3 dx, Wendland C2: 4 particles across the orifice,
#   ~11 across the detaching bubble; the cost allows no finer spacing on 2
#   cores in 30 minutes (dx = 0.35 mm: ~4.4 x the cost).
# - eos: velocity_scale 0.3, Mach 0.25: c_water = 1.2 m/s, c_air = 38 m/s;
#   the gas binds the step (acoustic, ~4 us).  The liquid's density varies by
#   ~7 % over the depth (B = 206 Pa against rho g H = 118 Pa): weakly
#   compressible, chosen for cost.
# - summation density, artificial viscosity 0.1, a 2 ms smooth start of the
#   inflow and the outlet: as in bubble2d.yaml.
# - interface.model diffuse with contact_angle 30 (angle through the water: a
#   water-wetted plate, docs/model.md, physics/diffuse.py wall_colour; since
#   session 49 the csf model reads it too, physics/csf.py (1w)).  At
#   this resolution the wall colour saturates near the contact line for any
#   angle below ~60 deg: 0 and 30 deg give the same foot (session 5).
# - width 0.35 mm (0.7 dx; the default is h = 0.65 mm, a third of the bubble's
#   radius at 10 ms) and mobility 1e-6 (1/5 of the acoustic rule's 5-7e-6):
#   with eps = h and M = 5e-6 the gas of the bubble drifted to a liquid-like
#   colour (Cahn-Hilliard dissolution of a bubble ~3 eps across); with these
#   two it stays at median C -0.5 .. -0.73.
# - end 68 ms: 4 ms past the detachment (64 ms since session 18, confirmed
#   after the monitor's 1 ms hold; 62 ms before, 5 ms past 56.6 ms).
# - the inflow buffer fills the whole bore of the plate up to its top face
#   (z = 0): the injected gas enters the pool with C = -1 (with a free bore
#   above the buffer the wetting bore walls coloured the gas liquid-like).
#
# Earlier defaults and attempts (all 4 particles per orifice, 2 ranks;
# docs/validation.md has the tables): 7.5 mm pool, p_b 1000 Pa, eps = h,
# M = 5e-6: a column on a spreading foot, gas drifting to C ~ +0.3, 56 mm^3
# at 35 ms, 81 mm^3 at 50 ms, a waist but no pinch-off before the surface;
# the same after the wetting fix with eps 0.35 mm, M 1e-6: 73 mm^3 at 45 ms,
# no neck; free-slip plate: the same; CSF (no contact-angle model): a dome
# spreading on the plate, stopped at 18 ms.
#
# Cost (python -m psph check configs/bubble.yaml): 10,760 particles (9,768
# fluid, 992 wall); 17,792 steps to 68 ms (session 18), 1.9e8 particle-steps;
# the default run took 24 min 43 s on 2 ranks (1,463 s in the time loop,
# 1.30e5 particle-steps/s, the machine otherwise idle).  (Session 5, the
# uncorrected stress, to 62 ms: 16,206 steps, 18 min 23 s.)
# Run it:
#   mpirun -n 2 python -m psph configs/bubble.yaml
#   (outputs in runs/bubble: bubbles.csv, detachments.csv, bubble_summary.txt,
#   bubbles.png, bubble_detach_000.png, bubble_last.png, snap_*.h5,
#   particles.xdmf)
#   --set interface.model=csf            the CSF model, with the contact angle below (session 49, 2 ranks): the foot spreads
#                                        to 2.46 mm by 20 ms, then retreats past the rim; DETACHES at 46.5-46.75 ms with
#                                        72.9 mm^3 (1.79 x Davidson-Schueler, 1.58 x Tate); add
#                                        --set interface.contact_angle=null for neutral walls (csf until session 49): no
#                                        detachment by 70 ms (111 mm^3 on a 2.4 mm foot; session 5: none by 62 ms)
#   --set interface.form=potential --set eos.background_pressure=50
#                                        the contact line held at the rim, no pinch-off by 62 ms (session 9)
#   --set time.end=0.15 --set params.top=0.018
#                                        on past the first detachment (session 27, 2 ranks, 4,806 s in the time
#                                        loop): detachments at 62.25-62.5 ms (95.4 mm^3) and 132.5-132.75 ms
#                                        (85.2 mm^3), BUBBLING FREQUENCY 14.2 Hz (Davidson-Schueler 40.9, Tate
#                                        36.1: outside the band); no water left the domain (its highest particle
#                                        16.5 mm).  Without params.top the pool rises out of the top from ~90 ms
#                                        (session 26: 16 % of the water gone by 125 ms)
#   --set params.W=0.0135 --set params.xo=0.0065 --set params.top=0.018 --set time.end=0.15
#                                        a 13.5 mm cell (session 30, 28,499 particles, 2 ranks, 7,690 s in the time
#                                        loop): detachments at 61.25-61.5 ms (93.7 mm^3) and 112.75-113.0 ms
#                                        (79.9 mm^3), BUBBLING FREQUENCY 19.4 Hz (0.47 x Davidson-Schueler): the first
#                                        bubble rises away at 0.17 m/s instead of being caught by the next gas, the
#                                        second is caught once and leaves with 104 mm^3; 4 of 17,496 water particles
#                                        splash out of the 18 mm top (for longer runs: params.top=0.020)
#   --set resolution.dx=4.0e-4 --set params.W=0.0088 --set params.xo=0.0046 --set params.top=0.0148
#   --set interface.width=2.8e-4 --set interface.mobility=6.4e-7 --set eos.background_pressure=187.5 --set time.end=0.072
#                                        refined once (session 31; 5 across the orifice, eps, M and p_b scaled with dx;
#                                        19,538 particles, ~2 h on 2 ranks): the same growth and foot (2.02 mm) to ~57 ms,
#                                        then a neck that takes 13 ms: DETACHES at 70.50-70.75 ms with 105.7 mm^3
#                                        (+11 %, 2.59 x Davidson-Schueler); params.top=0.0152 keeps the splash out of the outlet
#   --set interface.wall_stress=mirror   the walls close the Korteweg stress sum with the fluid particle's own stress
#                                        (session 32, 2 ranks): the foot stays at ~1.6 mm to 25 ms, then at the rim
#                                        (0.4-0.9 mm, a long neck); DETACHES at 53.00-53.25 ms with 86.5 mm^3 (2.12 x
#                                        Davidson-Schueler), re-joined by the next gas 3 ms later; a second realisation
#                                        (with params.top=0.018, session 33) at 59.25-59.5 ms with 94.7 mm^3 (2.32 x),
#                                        as large as the default: the narrower foot does not make the bubble smaller
#   --set interface.contact_angle=90     a neutral plate (session 32): the same growth and foot (median 2.13 mm against
#                                        2.15), no detachment by 68 ms (105 mm^3 attached, 7.6 mm tall)
#   --set params.Q=3.333e-6              another flow rate (with params.top=0.018, one rank, session 28: 200 cm^3/min
#                                        detaches 187 mm^3 at 59.0-59.25 ms, 150: 160 mm^3 at 69.5-69.75 ms after a
#                                        neck that reopened; the 9 mm cell confines these bubbles: docs/validation.md)
#
# References (VALIDATION.md): Davidson & Schueler V = 1.378 Q^1.2 g^-0.6 =
# 40.8 mm^3 (d_eq 4.27 mm, V/Q = 24.5 ms); Tate V = pi d_o sigma / (rho g) =
# 46.2 mm^3 (d_o = 2 mm, V/Q = 27.7 ms).
# The static limit (scripts/pinned_bubble_limit.py, Young-Laplace): the 2 mm
# rim holds at most 35.0 mm^3 (0.76 x Tate), a 2.15 mm foot 79.1 mm^3.
# Session 35 (scripts/pinned_bubble3d*.yaml, docs/validation.md): a bubble of
# 1.43 x that limit set on the rim pinches off in ~20 ms (wall_stress mirror)
# with or without the inflow; with it the next gas re-joins the slowly rising
# bubble, which leaves at 104 mm^3: the spread foot, the ~20 ms neck and the
# re-joining make the excess over the correlations.
# Session 36: that bubble leaves the rim with the acceleration of its buoyancy
# in excess of the rim's hold (force balance 5.9, measured 5.7-7.0 m/s^2; not
# p_b's friction); without gravity a bubble on the rim spreads over the 30 deg
# plate to a ~2.15 mm foot: the scene's foot is the model's wetting on 4
# particles per orifice (~60 deg through the water), not the inflow's doing.
name: bubble
dim: 3
params:
  rho_l: 1000.0
  g: 9.81
  H: 0.012            # water depth above the plate [m]
  Q: 1.667e-6         # air flow rate [m^3/s] (100 cm^3/min)
  D: 0.002            # orifice diameter [m]: the bore, the inflow buffer and the monitor's orifice use D/2
  top: 0.015          # top of the domain [m]; the gas outlet zone is its last 2 mm.  Past the first
                      # detachment the pool (81 mm^2) rises by the volume of the gas in it, into the
                      # outlet zone from ~60 ms and out of the top from ~90 ms (session 26: 16 % of the
                      # water gone by 125 ms); for longer runs --set params.top=0.018 (session 27: no
                      # water lost to 150 ms)
  W: 0.009            # periodic cell width in x and y [m] (2 bubble diameters).  It confines the
                      # detached bubble: released at rest it rises 27 % less by 20 ms than in an
                      # 18 mm cell; 13.5 mm comes within 4.4 % (session 29, scripts/rising_bubble3d.yaml).
                      # A wider cell: --set params.W=0.0135 --set params.xo=0.0065 (the "Run it" line
                      # in the header: 19.4 Hz there against 14.2 Hz here, the same detached volume)
  xo: "W/2"           # the orifice's axis (x = y = xo): keep it between lattice rows, a whole multiple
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
  end: 0.068           # the first bubble detaches at ~64 ms (header; 56.6 ms before session 18's tension calibration)
output:
  snapshot_every: 0.001
  fields: [gid, x, v, rho, p, kind, phase, zone, C]
