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
  horizon: 20
  mppi_dt: 0.015
  alpha: 1.0
  sigma:
  - 0.18879468509415973
  - 0.18879468509415973
  Q:
  - 25.85692091606679
  - 0.6730156332020808
  - 0.4186252211165095
  - 0.49377064557411876
  R:
  - 0.06741444888425567
  - 0.06741444888425567
  P:
  - 15.849767318823838
  - 10.696729511224122
  - 2.0
  - 2.0
  terminal_coeff: 277744.33989367716
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 5
  rollout_unroll: 0
  seed: 100
  lambda: 879.7099375797281
detector:
  name: call_gap
  threshold: 0.10370411177642162
warm_start:
  name: zero
  policy: null
  vmax: null
