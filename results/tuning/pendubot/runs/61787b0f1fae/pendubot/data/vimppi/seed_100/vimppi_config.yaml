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
  mppi_dt: 0.03
  ess_target: 13.626080150660183
  alpha: 1.0
  sigma:
  - 0.3719827979028765
  - 0.3719827979028765
  Q:
  - 4.61596061238488
  - 0.4492281025777443
  - 0.041766115060215506
  - 0.27042919822543343
  R:
  - 0.09254231065661325
  - 0.09254231065661325
  P:
  - 3.663673212281667
  - 4.074390671154485
  - 2.0
  - 2.0
  terminal_coeff: 15639.931224719185
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 2
  rollout_unroll: 0
  seed: 100
  lambda: 50.0
detector:
  name: call_gap
  threshold: 0.07494267836848212
warm_start:
  name: zero
  policy: null
  vmax: null
