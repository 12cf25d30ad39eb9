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
  mppi_dt: 0.025
  alpha: 1.0
  sigma:
  - 0.03342383188683606
  - 0.03342383188683606
  Q:
  - 2.514457604287467
  - 0.545459771015175
  - 0.12230594931360272
  - 0.08449384496257002
  R:
  - 0.5671750342175702
  - 0.5671750342175702
  P:
  - 5.4675431968513095
  - 8.64551309723134
  - 2.0
  - 2.0
  terminal_coeff: 341290.71531290683
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 1
  rollout_unroll: 0
  seed: 102
  lambda: 7.7638557295039465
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
  enter: 0.4505386482897417
  leave: 2.0
  while_active: skip
