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
  - 0.04175635913237735
  - 0.04175635913237735
  Q:
  - 16.54014786230386
  - 0.3120336791736228
  - 0.049453236439552836
  - 0.10926481555899104
  R:
  - 5.807773693017586
  - 5.807773693017586
  P:
  - 1.3669157837369248
  - 14.838729269297124
  - 2.0
  - 2.0
  terminal_coeff: 2423.224390060892
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 4
  rollout_unroll: 0
  seed: 4
  lambda: 21.61963407140023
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
  enter: 0.3100781134424885
  leave: 2.0
  while_active: skip
