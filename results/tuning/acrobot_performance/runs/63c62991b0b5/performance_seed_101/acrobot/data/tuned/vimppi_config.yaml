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
  - 0.24252715181071263
  - 0.24252715181071263
  Q:
  - 2.427848551015915
  - 1.7105267238723216
  - 0.43883952358011497
  - 0.05269811948231224
  R:
  - 0.04873140002928398
  - 0.04873140002928398
  P:
  - 2.760259489564773
  - 3.22437717585608
  - 2.0
  - 2.0
  terminal_coeff: 190891.71584870882
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 1
  rollout_unroll: 0
  seed: 101
  lambda: 279.96118270316737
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
