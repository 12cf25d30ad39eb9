robot: pendubot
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
  horizon: 16
  mppi_dt: 0.03
  ess_target: 7.824479385382856
  alpha: 1.0
  sigma:
  - 0.4522613543256414
  - 0.4522613543256414
  Q:
  - 6.748240071459113
  - 0.5545343408997163
  - 0.03541202449763512
  - 0.17879012652432566
  R:
  - 0.030620754168409613
  - 0.030620754168409613
  P:
  - 2.125985685503236
  - 2.2257238118184395
  - 2.0
  - 2.0
  terminal_coeff: 295682.28795632394
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 1
  rollout_unroll: 0
  seed: 100
  lambda: 50.0
detector:
  name: call_gap
  threshold: 0.03336269957389861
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
  enter: 0.395472894408513
  leave: 2.0
  while_active: plan
