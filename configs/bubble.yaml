name: bubble
dim: 3
params:
  rho_l: 1000.0
  g: 9.81
  H: 0.0075           # water depth above the plate [m]
  Q: 1.667e-6         # air flow rate [m^3/s] (100 cm^3/min)
  D: 0.002            # orifice diameter [m]
domain:
  lo: [0.0, 0.0, -0.003]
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
  mobility: 5.0e-6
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
  - shape: {cylinder: {center: [0.0045, 0.0045, 0.0], radius: 0.001, axis: 2, lo: -0.003, hi: -0.001}}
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
  end: 0.035
output:
  snapshot_every: 0.001
  fields: [gid, x, v, rho, p, kind, phase, zone, C]
