robot: acrobot
model:
  Ir: 6.287203962819607e-05
  b1: 0.001
  b2: 0.001
  cf1: 0.16
  cf2: 0.12
torque_limit: null
passive_torque: 0.5
controller_dt: 0.006
dtype: float32
goal:
- 3.141592653589793
- 0.0
- 0.0
- 0.0
mppi:
  samples: 1024
  horizon: 20
  mppi_dt: 0.02
  alpha: 1.0
  sigma:
  - 0.5
  - 0.8
  Q:
  - 10.0
  - 1.0
  - 0.1
  - 0.1
  R:
  - 0.1
  - 0.1
  P:
  - 5.0
  - 5.0
  - 2.0
  - 2.0
  terminal_coeff: 1000000.0
  velocity_bound: 17.0
  velocity_bound_weight: 100000.0
  angle_bound: 3.64
  angle_bound_weight: 10.0
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 1
  rollout_unroll: 0
  codegen: fast
  seed: 0
  lambda: 50.0
detector:
  name: call_gap
  threshold: 0.02
warm_start:
  name: zero
  policy: null
  vmax: null
stabilizer:
  name: lqr
  lqr_Q:
  - 1.0
  - 1.0
  - 0.1
  - 0.1
  lqr_R: 1.0
  lqr_R_passive: 3.0
  enter: 1.0
  leave: 2.0
  while_active: skip
estimator:
  delay: 0.0
  velocity_filter: none
  velocity_gain: 0.05
  reset_gap: 0.02
  delay_estimate: false
  delay_max: 0.05
  delay_step: 0.002
  delay_memory: 1.0
identification:
  enabled: true
  parameters:
  - inertia
  - mass
  - motor
  - damping
  - coulomb
  window: 0.05
  residual_std: 0.005
  gate: 4.0
  min_speed: 0.5
  prior_relative: 0.6
  prior_motor: 0.0001
  prior_damping: 0.1
  prior_coulomb: 0.2
  update_interval: 0.1
