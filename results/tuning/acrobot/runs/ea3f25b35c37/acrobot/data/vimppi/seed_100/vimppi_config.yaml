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
  ess_target: 17.51252021805665
  alpha: 1.0
  sigma:
  - 0.1773654394071684
  - 0.1773654394071684
  Q:
  - 6.169399272912411
  - 0.9239092622271458
  - 0.24976831590937054
  - 0.13853853461945564
  R:
  - 0.2211242285260414
  - 0.2211242285260414
  P:
  - 8.603383454403119
  - 2.434471038988566
  - 2.0
  - 2.0
  terminal_coeff: 1093053.282060662
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 5
  rollout_unroll: 0
  seed: 100
  lambda: 50.0
detector:
  name: call_gap
  threshold: 0.03548138687125123
warm_start:
  name: zero
  policy: null
  vmax: null
