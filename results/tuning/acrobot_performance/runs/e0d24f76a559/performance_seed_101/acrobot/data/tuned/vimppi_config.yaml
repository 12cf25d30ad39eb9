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
  ess_target: 32.30794045266671
  alpha: 1.0
  sigma:
  - 0.1534725184780637
  - 0.1534725184780637
  Q:
  - 7.8212107680115075
  - 1.5993783676618296
  - 0.1500390888724024
  - 1.214999214685138
  R:
  - 15.560311153802827
  - 15.560311153802827
  P:
  - 3.4358028860348435
  - 12.787454652400855
  - 2.0
  - 2.0
  terminal_coeff: 130490.7355036239
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 1
  rollout_unroll: 0
  seed: 101
  lambda: 50.0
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
