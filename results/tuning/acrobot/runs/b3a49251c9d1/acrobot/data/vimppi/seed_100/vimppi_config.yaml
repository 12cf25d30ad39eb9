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
  horizon: 16
  mppi_dt: 0.015
  alpha: 1.0
  sigma:
  - 0.09023793171858095
  - 0.09023793171858095
  Q:
  - 6.467755383844039
  - 4.237796522046963
  - 0.17336207031376324
  - 0.07915225335749668
  R:
  - 0.10316487109881926
  - 0.10316487109881926
  P:
  - 1.133048584012654
  - 2.252101310786161
  - 2.0
  - 2.0
  terminal_coeff: 125653.82447135786
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 3
  rollout_unroll: 0
  seed: 100
  lambda: 2493.625011602473
detector:
  name: call_gap
  threshold: 0.008084879238786685
warm_start:
  name: zero
  policy: null
  vmax: null
