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
  horizon: 32
  mppi_dt: 0.025
  alpha: 1.0
  sigma:
  - 0.20934386819128287
  - 0.20934386819128287
  Q:
  - 19.914454972815324
  - 0.21121782103287468
  - 0.02443218042739098
  - 0.03800645761169655
  R:
  - 0.0817556010519902
  - 0.0817556010519902
  P:
  - 1.6032249633263118
  - 13.752709694452255
  - 2.0
  - 2.0
  terminal_coeff: 373845.6241340356
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 4
  rollout_unroll: 0
  seed: 101
  lambda: 20582.59164559556
detector:
  name: call_gap
  threshold: 0.011090537909065458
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
  enter: 0.5555604289976449
  leave: 2.0
  while_active: plan
