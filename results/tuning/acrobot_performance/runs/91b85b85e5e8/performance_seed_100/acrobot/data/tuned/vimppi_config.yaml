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
  horizon: 32
  mppi_dt: 0.025
  alpha: 1.0
  sigma:
  - 0.03503168576947501
  - 0.03503168576947501
  Q:
  - 8.08712597402356
  - 0.5677798104835793
  - 0.256877677304107
  - 0.13078698120912827
  R:
  - 10.776168674115628
  - 10.776168674115628
  P:
  - 2.466419812219052
  - 17.280455104694397
  - 2.0
  - 2.0
  terminal_coeff: 6960553.3730352735
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 1
  rollout_unroll: 0
  seed: 100
  lambda: 44.47003119626647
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
  enter: 0.3561784324763825
  leave: 2.0
  while_active: skip
