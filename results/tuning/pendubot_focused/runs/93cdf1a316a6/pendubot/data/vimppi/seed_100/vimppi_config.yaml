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
  - 0.3031656234874416
  - 0.3031656234874416
  Q:
  - 20.644003081946085
  - 1.138658216755796
  - 0.14374149920127874
  - 0.20602329330178515
  R:
  - 0.04221578261293499
  - 0.04221578261293499
  P:
  - 3.223204942138076
  - 3.6376859955611125
  - 2.0
  - 2.0
  terminal_coeff: 1194174.339751683
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 1
  rollout_unroll: 0
  seed: 100
  lambda: 57.55147124691044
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
  enter: 1.2378286832581928
  leave: 2.0
  while_active: plan
