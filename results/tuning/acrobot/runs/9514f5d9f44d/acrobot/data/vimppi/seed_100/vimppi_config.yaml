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
  mppi_dt: 0.015
  ess_target: 4.460575398147624
  alpha: 1.0
  sigma:
  - 0.09364461854270811
  - 0.09364461854270811
  Q:
  - 6.0737458029248295
  - 0.563223615027192
  - 0.29523824521373593
  - 0.14021344394884264
  R:
  - 0.06703122552100504
  - 0.06703122552100504
  P:
  - 7.091272143785937
  - 2.9615589857022737
  - 2.0
  - 2.0
  terminal_coeff: 189011.47058639897
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 4
  rollout_unroll: 0
  seed: 100
  lambda: 50.0
detector:
  name: call_gap
  threshold: 0.10070131879503158
warm_start:
  name: zero
  policy: null
  vmax: null
