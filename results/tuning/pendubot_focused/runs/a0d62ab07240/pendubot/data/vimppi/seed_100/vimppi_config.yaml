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
  mppi_dt: 0.015
  alpha: 1.0
  sigma:
  - 0.4760789525928242
  - 0.4760789525928242
  Q:
  - 11.58015712752717
  - 0.3020364320325877
  - 0.18608977389906944
  - 0.2830601438373123
  R:
  - 0.050696607397785594
  - 0.050696607397785594
  P:
  - 2.1685231875945368
  - 2.4713322285037482
  - 2.0
  - 2.0
  terminal_coeff: 361771.81518102513
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 1
  rollout_unroll: 0
  seed: 100
  lambda: 10.967818883343025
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
  enter: 0.7711325991405784
  leave: 2.0
  while_active: plan
