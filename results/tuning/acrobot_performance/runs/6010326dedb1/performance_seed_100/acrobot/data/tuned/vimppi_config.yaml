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
  horizon: 28
  mppi_dt: 0.025
  ess_target: 63.81363544064108
  alpha: 1.0
  sigma:
  - 0.1195417880145449
  - 0.1195417880145449
  Q:
  - 24.669648360555577
  - 0.2926648380063794
  - 0.3809535616856405
  - 0.038702281771190526
  R:
  - 13.646986024871579
  - 13.646986024871579
  P:
  - 5.364294929999793
  - 3.7990281883918895
  - 2.0
  - 2.0
  terminal_coeff: 11434.638743472182
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 4
  rollout_unroll: 0
  seed: 100
  lambda: 50.0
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
  enter: 1.356184436143986
  leave: 2.0
  while_active: skip
