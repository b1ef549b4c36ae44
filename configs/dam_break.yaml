# 2D dam break (Martin & Moyce 1952): a water column a wide and 2a high
# collapses in a tank; the surge front x/a against t sqrt(2 g / a).
name: dam_break
dim: 2
params: {a: 0.1, g: 9.81, rho: 1000.0}
domain:
  lo: [0.0, 0.0]
  hi: [0.5, 0.3]             # the top (y+) is open
resolution:
  dx: 0.005                  # 20 particles across the column
phases:
  water: {rho0: 1000.0, mu: 1.0e-3}
eos:
  velocity_scale: 2.0        # about sqrt(2 g 2a)
density: {method: continuity}
viscosity: {artificial_alpha: 0.1}
body_force: [0.0, -9.81]
fluid:
  - shape: {box: {lo: [0.0, 0.0], hi: [0.1, 0.2]}}
    phase: water
    pressure: "rho*g*(0.2 - y)"
walls:
  - faces: [x-, x+, y-]
time:
  end: 0.4
output:
  snapshot_every: 0.02
