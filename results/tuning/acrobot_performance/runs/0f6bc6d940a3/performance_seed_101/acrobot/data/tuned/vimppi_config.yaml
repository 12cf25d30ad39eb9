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
  - 0.04820495005185181
  - 0.04820495005185181
  Q:
  - 5.5731743853540205
  - 0.5329542643589688
  - 0.17914067836848063
  - 0.07005593141937062
  R:
  - 7.7309857791385195
  - 7.7309857791385195
  P:
  - 1.8482640635799872
  - 18.15702421226792
  - 2.0
  - 2.0
  terminal_coeff: 407830.04837320413
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 1
  rollout_unroll: 0
  seed: 101
  lambda: 28.72074099811676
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
