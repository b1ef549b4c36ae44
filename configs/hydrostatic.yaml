# Water column at rest in a tank under gravity: p = rho g (H - y).
name: hydrostatic
dim: 2
params: {H: 0.1, g: 9.81, rho: 1000.0}
domain:
  lo: [0.0, 0.0]
  hi: [0.1, 0.15]            # the top (y+) is open
resolution:
  dx: 0.005                  # 20 particles over the depth
phases:
  water: {rho0: 1000.0, mu: 1.0e-3}
eos:
  velocity_scale: 1.4        # sqrt(2 g H)
density: {method: continuity}   # free surface: no kernel deficiency in rho
viscosity: {artificial_alpha: 0.05}
body_force: [0.0, -9.81]
fluid:
  - shape: {box: {lo: [0.0, 0.0], hi: [0.1, 0.1]}}
    phase: water
    pressure: "rho*g*(H - y)"
walls:
  - faces: [x-, x+, y-]
time:
  end: 1.0
output:
  snapshot_every: 0.1
