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
  horizon: 24
  mppi_dt: 0.02
  alpha: 1.0
  sigma:
  - 0.06736118629661768
  - 0.06736118629661768
  Q:
  - 21.319996709478687
  - 4.427023820243795
  - 0.06288343872719054
  - 0.2840172149807101
  R:
  - 1.194416486955466
  - 1.194416486955466
  P:
  - 6.3091933100674
  - 2.0504762316215
  - 2.0
  - 2.0
  terminal_coeff: 6471367.240175244
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 5
  rollout_unroll: 0
  seed: 102
  lambda: 2571.7938386050846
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
  enter: 0.7083668375291434
  leave: 2.0
  while_active: skip
