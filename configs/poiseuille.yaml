# Plane Poiseuille flow between no-slip plates (Morris, Fox & Zhu 1997).
# u_max = F L^2 / (8 nu) = 2.5e-5 m/s, Re = 0.025; steady after ~ L^2/nu = 1 s.
name: poiseuille
dim: 2
domain:
  lo: [0.0, 0.0]
  hi: [2.0e-4, 1.0e-3]       # 8 spacings along the periodic flow direction
  periodic: [true, false]
resolution:
  dx: 2.5e-5                 # 40 particles across the channel
  h_factor: 2.0
  kernel: wendland_c2
phases:
  water: {rho0: 1000.0, mu: 1.0e-3}
eos:
  velocity_scale: 2.5e-5     # c0 = U / mach
  mach: 0.1
body_force: [2.0e-4, 0.0]    # driving force per unit mass (m/s^2)
fluid:
  - shape: {all: true}
    phase: water
walls:
  - faces: [y-, y+]
time:
  end: 1.0
output:
  snapshot_every: 0.1
