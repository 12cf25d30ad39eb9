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
  horizon: 32
  mppi_dt: 0.025
  alpha: 1.0
  sigma:
  - 0.44010395201940883
  - 0.44010395201940883
  Q:
  - 6.529191994570572
  - 0.813472756938657
  - 1.2158407797636244
  - 0.8192528743050894
  R:
  - 2.586400325651038
  - 2.586400325651038
  P:
  - 1.3807376765467039
  - 19.292190115159002
  - 2.0
  - 2.0
  terminal_coeff: 719391.3279071272
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 4
  rollout_unroll: 0
  seed: 100
  lambda: 265.85433487274304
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
  enter: 1.0620776403938317
  leave: 2.0
  while_active: skip
