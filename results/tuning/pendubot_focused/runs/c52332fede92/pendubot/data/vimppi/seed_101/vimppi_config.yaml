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
  horizon: 20
  mppi_dt: 0.015
  alpha: 1.0
  sigma:
  - 0.23310298262019719
  - 0.23310298262019719
  Q:
  - 29.365021727529744
  - 0.3242733524593989
  - 0.11777612106718399
  - 0.030348786281400395
  R:
  - 0.08761004487820509
  - 0.08761004487820509
  P:
  - 6.517922781249471
  - 8.68534470557793
  - 2.0
  - 2.0
  terminal_coeff: 4167679.795789953
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 2
  rollout_unroll: 0
  seed: 101
  lambda: 27.009187745182867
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
  enter: 1.4327616255161582
  leave: 2.0
  while_active: plan
