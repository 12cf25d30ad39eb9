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
  mppi_dt: 0.025
  alpha: 1.0
  sigma:
  - 0.06976959722301067
  - 0.06976959722301067
  Q:
  - 17.693427668355323
  - 0.6531693374443124
  - 0.05962479545734036
  - 0.0852997428299872
  R:
  - 14.755278621875313
  - 14.755278621875313
  P:
  - 1.812892057587065
  - 6.017732752350723
  - 2.0
  - 2.0
  terminal_coeff: 1029.6568371775109
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 5
  rollout_unroll: 0
  seed: 100
  lambda: 57.97334365321286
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
  enter: 0.2561145218505044
  leave: 2.0
  while_active: skip
