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
  - 0.15607559783028366
  - 0.15607559783028366
  Q:
  - 21.822950217605865
  - 1.3859794587380003
  - 0.11559445297502222
  - 0.239198342089149
  R:
  - 0.04688558109759953
  - 0.04688558109759953
  P:
  - 2.0761049234975935
  - 3.994416683143855
  - 2.0
  - 2.0
  terminal_coeff: 4675702.1623083595
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 2
  rollout_unroll: 0
  seed: 100
  lambda: 13.62564157185162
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
  enter: 0.5945730228403862
  leave: 2.0
  while_active: plan
