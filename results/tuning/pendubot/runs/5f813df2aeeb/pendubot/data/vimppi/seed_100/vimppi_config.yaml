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
  horizon: 12
  mppi_dt: 0.025
  ess_target: 9.685946023744874
  alpha: 1.0
  sigma:
  - 0.5770830138499614
  - 0.5770830138499614
  Q:
  - 2.5159749070803583
  - 0.30827690268172464
  - 0.06854360027439486
  - 0.07334280485859168
  R:
  - 0.030098591910177903
  - 0.030098591910177903
  P:
  - 6.882931093573126
  - 2.719920058780595
  - 2.0
  - 2.0
  terminal_coeff: 203137.15088941556
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 1
  rollout_unroll: 0
  seed: 100
  lambda: 50.0
detector:
  name: call_gap
  threshold: 0.12011675796544599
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
  enter: 0.2503561244175189
  leave: 2.0
  while_active: plan
