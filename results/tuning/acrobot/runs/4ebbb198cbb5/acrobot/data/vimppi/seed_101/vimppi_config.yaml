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
  alpha: 1.0
  sigma:
  - 0.24793161841727435
  - 0.24793161841727435
  Q:
  - 4.290333388873848
  - 1.2175709979503253
  - 0.021297094947887504
  - 0.0627840948630537
  R:
  - 0.37466578123285216
  - 0.37466578123285216
  P:
  - 4.251301244099554
  - 15.034714474196269
  - 2.0
  - 2.0
  terminal_coeff: 703065.4536446386
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 4
  rollout_unroll: 0
  seed: 101
  lambda: 6.842727261921558
detector:
  name: call_gap
  threshold: 0.1255037973409461
warm_start:
  name: zero
  policy: null
  vmax: null
