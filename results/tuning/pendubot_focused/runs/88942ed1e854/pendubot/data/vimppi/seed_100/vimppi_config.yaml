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
  mppi_dt: 0.015
  alpha: 1.0
  sigma:
  - 0.2239564881014663
  - 0.2239564881014663
  Q:
  - 11.807603577373769
  - 1.660208467967318
  - 0.17641983426890964
  - 0.24334280793478347
  R:
  - 0.08857758582136056
  - 0.08857758582136056
  P:
  - 2.316471268111907
  - 2.9160572970304672
  - 2.0
  - 2.0
  terminal_coeff: 1259425.3363607468
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 2
  rollout_unroll: 0
  seed: 100
  lambda: 10.965746686234601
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
  enter: 1.2061677135297115
  leave: 2.0
  while_active: plan
