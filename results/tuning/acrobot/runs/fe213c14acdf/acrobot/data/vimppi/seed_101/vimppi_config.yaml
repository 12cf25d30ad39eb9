robot: acrobot
model: null
torque_limit: null
controller_dt: 0.002
dtype: float32
goal:
- 3.141592653589793
- 0.0
- 0.0
- 0.0
mppi:
  samples: 1024
  horizon: 28
  mppi_dt: 0.015
  ess_target: 6.967316254933235
  alpha: 1.0
  sigma:
  - 0.17280847807138316
  - 0.17280847807138316
  Q:
  - 14.282718362713092
  - 1.037251438925719
  - 0.06545236004644256
  - 0.11912965197084954
  R:
  - 0.06665571664986285
  - 0.06665571664986285
  P:
  - 5.625146972988083
  - 10.326479047400346
  - 2.0
  - 2.0
  terminal_coeff: 2868294.9182008537
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 5
  rollout_unroll: 0
  seed: 101
  lambda: 50.0
detector:
  name: call_gap
  threshold: 0.05302919700589518
warm_start:
  name: zero
  policy: null
  vmax: null
