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
  horizon: 24
  mppi_dt: 0.02
  ess_target: 73.53341103586925
  alpha: 1.0
  sigma:
  - 0.1418158712049495
  - 0.1418158712049495
  Q:
  - 13.18379523578351
  - 0.2868739779463193
  - 0.3672196220310877
  - 0.028747196565858054
  R:
  - 0.0676518237580513
  - 0.0676518237580513
  P:
  - 3.9194717547534057
  - 3.240275611181228
  - 2.0
  - 2.0
  terminal_coeff: 212252.55839057744
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 5
  rollout_unroll: 0
  seed: 100
  lambda: 50.0
detector:
  name: call_gap
  threshold: 0.07893733529886737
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
  enter: 1.374921547426288
  leave: 2.0
  while_active: plan
estimator:
  delay: 0.0
  velocity_filter: observer
  velocity_gain: 1.0
  reset_gap: 0.02
  delay_estimate: false
  delay_max: 0.05
  delay_step: 0.002
  delay_memory: 1.0
