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
  - 0.2826099700005441
  - 0.2826099700005441
  Q:
  - 16.138457610219902
  - 0.6900580217327593
  - 0.26462111602642596
  - 0.21018659669797113
  R:
  - 0.09599329381922082
  - 0.09599329381922082
  P:
  - 4.206888998908621
  - 1.9910556044467553
  - 2.0
  - 2.0
  terminal_coeff: 9777840.65903213
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 1
  rollout_unroll: 0
  seed: 101
  lambda: 19.954114227671806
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
  enter: 1.0625704401948055
  leave: 2.0
  while_active: plan
