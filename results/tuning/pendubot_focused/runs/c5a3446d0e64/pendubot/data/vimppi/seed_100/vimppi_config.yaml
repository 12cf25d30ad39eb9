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
  horizon: 24
  mppi_dt: 0.015
  alpha: 1.0
  sigma:
  - 0.15167800158637612
  - 0.15167800158637612
  Q:
  - 19.710396023836832
  - 2.231552394018394
  - 0.2548720415085096
  - 0.282473431801815
  R:
  - 0.04500435237300704
  - 0.04500435237300704
  P:
  - 2.3753875609559985
  - 3.694119529656544
  - 2.0
  - 2.0
  terminal_coeff: 1923846.8753101416
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 2
  rollout_unroll: 0
  seed: 100
  lambda: 27.98222729181368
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
  enter: 1.108550657343416
  leave: 2.0
  while_active: plan
