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
  horizon: 16
  mppi_dt: 0.025
  alpha: 1.0
  sigma:
  - 0.304038188048142
  - 0.304038188048142
  Q:
  - 21.01433464669894
  - 0.3519669962199192
  - 0.05082833016779881
  - 0.2932480877100637
  R:
  - 3.5398973962309763
  - 3.5398973962309763
  P:
  - 7.2831847697542935
  - 4.73034345487788
  - 2.0
  - 2.0
  terminal_coeff: 19951.276218236508
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 3
  rollout_unroll: 0
  seed: 100
  lambda: 5.71784598361961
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
  enter: 0.27315875106306614
  leave: 2.0
  while_active: skip
