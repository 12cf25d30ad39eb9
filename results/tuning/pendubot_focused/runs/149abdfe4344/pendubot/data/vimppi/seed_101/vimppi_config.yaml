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
  - 0.3868734354718089
  - 0.3868734354718089
  Q:
  - 14.416697644825016
  - 0.31820834225685823
  - 0.14991696395487536
  - 0.22815843447490505
  R:
  - 0.13930051046611727
  - 0.13930051046611727
  P:
  - 2.8510186033433547
  - 2.7140291050206042
  - 2.0
  - 2.0
  terminal_coeff: 1074145.2503251093
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 2
  rollout_unroll: 0
  seed: 101
  lambda: 19.1959976588595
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
  enter: 0.7103575416188713
  leave: 2.0
  while_active: plan
