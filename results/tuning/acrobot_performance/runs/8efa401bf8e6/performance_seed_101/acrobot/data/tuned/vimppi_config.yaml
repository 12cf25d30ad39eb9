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
  mppi_dt: 0.03
  alpha: 1.0
  sigma:
  - 0.10377430576103903
  - 0.10377430576103903
  Q:
  - 2.458693240563192
  - 1.8580802889054358
  - 0.27178964355364
  - 0.0678904953672566
  R:
  - 0.7426328499069241
  - 0.7426328499069241
  P:
  - 1.3530791391050796
  - 6.384672850423817
  - 2.0
  - 2.0
  terminal_coeff: 5214165.242447226
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 2
  rollout_unroll: 0
  seed: 101
  lambda: 93.51961750884244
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
  enter: 0.25917118884343604
  leave: 2.0
  while_active: skip
