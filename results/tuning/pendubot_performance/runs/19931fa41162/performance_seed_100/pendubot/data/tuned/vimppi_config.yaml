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
  horizon: 28
  mppi_dt: 0.025
  alpha: 1.0
  sigma:
  - 0.04122478574124348
  - 0.04122478574124348
  Q:
  - 23.95201392506169
  - 0.4536887852877878
  - 0.1199522395205453
  - 0.04472015273434423
  R:
  - 2.690517174823037
  - 2.690517174823037
  P:
  - 1.1016423173006382
  - 8.008294521421076
  - 2.0
  - 2.0
  terminal_coeff: 1499.209147135784
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 2
  rollout_unroll: 0
  seed: 100
  lambda: 3930.2418356716535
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
  enter: 0.4244514050860755
  leave: 2.0
  while_active: skip
