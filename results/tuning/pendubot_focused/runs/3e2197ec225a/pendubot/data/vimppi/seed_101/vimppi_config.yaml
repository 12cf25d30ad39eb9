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
  horizon: 32
  mppi_dt: 0.015
  alpha: 1.0
  sigma:
  - 0.1989360367334216
  - 0.1989360367334216
  Q:
  - 29.92845334767999
  - 1.3153208039443027
  - 0.15273792594229685
  - 0.26760051579988375
  R:
  - 0.25551171618193363
  - 0.25551171618193363
  P:
  - 1.5825105001501005
  - 2.2377068494632626
  - 2.0
  - 2.0
  terminal_coeff: 2617874.924433287
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 1
  rollout_unroll: 0
  seed: 101
  lambda: 37.104949516482655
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
  enter: 0.3511795263487414
  leave: 2.0
  while_active: plan
