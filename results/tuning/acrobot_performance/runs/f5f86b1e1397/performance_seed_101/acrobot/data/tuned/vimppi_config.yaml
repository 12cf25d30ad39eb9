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
  mppi_dt: 0.02
  alpha: 1.0
  sigma:
  - 0.1346974311208125
  - 0.1346974311208125
  Q:
  - 43.40877800881978
  - 1.5896066112599205
  - 0.14084456498960934
  - 0.3264498128164827
  R:
  - 0.022835450855468287
  - 0.022835450855468287
  P:
  - 2.639875842728394
  - 8.373036814743797
  - 2.0
  - 2.0
  terminal_coeff: 14464.733242813649
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 3
  rollout_unroll: 0
  seed: 101
  lambda: 3980.9536725967837
detector:
  name: call_gap
  threshold: 0.02
warm_start:
  name: zero
  policy: null
  vmax: null
stabilizer:
  name: none
  lqr_Q:
  - 1.0
  - 1.0
  - 0.1
  - 0.1
  lqr_R: 1.0
  enter: 1.0
  leave: 2.0
  while_active: skip
