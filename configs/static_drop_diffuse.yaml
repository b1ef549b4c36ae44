# Static drop (Laplace law), Cahn-Hilliard diffuse interface (interface.model: diffuse, DI-SPH).
# R = 0.25 in a periodic unit square, rho = 1 and nu = 0.05 in both phases,
# sigma = 1: the pressure jump is sigma / R = 4 (2D).  40 particles per diameter.
# `python -m psph validate static_drop --model diffuse` runs the same case at several resolutions.
# The interface width defaults to h, the mobility to the largest one whose explicit
# Cahn-Hilliard limit does not bind below the acoustic one (both logged at the start).
name: static_drop_diffuse
dim: 2
domain:
  lo: [0.0, 0.0]
  hi: [1.0, 1.0]
  periodic: [true, true]
resolution:
  dx: 0.0125                 # 80 x 80 particles, 40 across the drop
  h_factor: 1.5
phases:
  ambient: {rho0: 1.0, mu: 0.05}
  drop: {rho0: 1.0, mu: 0.05}
eos:
  sound_speed: 20.0
  background_pressure: 53.0  # ~ sigma / h: keeps p > 0 in the interface layer (docs/model.md)
interface:
  model: diffuse
  sigma: 1.0
  liquid: drop
  form: stress               # Korteweg stress (momentum-conserving); potential: -C grad phi (Eq. 18)
  laplacian: brookshaw       # or second_derivative (the paper's Eq. 15/17)
  contact_angle: 90.0        # (no walls here)
fluid:
  - shape: {difference: [{all: true}, {circle: {center: [0.5, 0.5], radius: 0.25}}]}
    phase: ambient
  - shape: {circle: {center: [0.5, 0.5], radius: 0.25}}
    phase: drop
time:
  end: 1.0
output:
  snapshot_every: 0.1
  fields: [gid, x, v, rho, p, kind, phase, C, phi]
