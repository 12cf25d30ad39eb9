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
  horizon: 20
  mppi_dt: 0.025
  alpha: 1.0
  sigma:
  - 0.13182926717213453
  - 0.13182926717213453
  Q:
  - 7.525800020227105
  - 2.538785130465993
  - 0.04283859586161808
  - 0.1013685656342897
  R:
  - 0.03549898222518525
  - 0.03549898222518525
  P:
  - 12.606660266359393
  - 5.594965846327863
  - 2.0
  - 2.0
  terminal_coeff: 4816707.7957419595
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 3
  rollout_unroll: 0
  seed: 100
  lambda: 16.328616032997154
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
  enter: 0.49801368228988024
  leave: 2.0
  while_active: plan
