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
  mppi_dt: 0.025
  alpha: 1.0
  sigma:
  - 0.1412123471767301
  - 0.1412123471767301
  Q:
  - 3.1455808279780717
  - 0.28317204394209977
  - 0.18271770077362703
  - 0.0539540380695482
  R:
  - 0.27663881795431927
  - 0.27663881795431927
  P:
  - 6.527398012973223
  - 3.7630991772818234
  - 2.0
  - 2.0
  terminal_coeff: 20395.994207616663
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 3
  rollout_unroll: 0
  seed: 100
  lambda: 8.689822298251482
detector:
  name: call_gap
  threshold: 0.006682608119671165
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
  enter: 0.44981043466412235
  leave: 2.0
  while_active: plan
