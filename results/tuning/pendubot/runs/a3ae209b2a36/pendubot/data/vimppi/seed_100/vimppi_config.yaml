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
  mppi_dt: 0.03
  ess_target: 20.361233544456482
  alpha: 1.0
  sigma:
  - 0.4687242793003575
  - 0.4687242793003575
  Q:
  - 2.7577313366947176
  - 3.847545475273991
  - 0.12036486360201502
  - 0.12098738310157797
  R:
  - 0.04597960297390973
  - 0.04597960297390973
  P:
  - 5.860129843971032
  - 2.4491983849319383
  - 2.0
  - 2.0
  terminal_coeff: 29626.905621875154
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
  threshold: 0.020665785244474936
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
  enter: 0.2761958003174443
  leave: 2.0
  while_active: plan
