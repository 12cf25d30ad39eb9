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
  mppi_dt: 0.015
  alpha: 1.0
  sigma:
  - 0.08323473573434681
  - 0.08323473573434681
  Q:
  - 29.24639291622444
  - 0.35048129528462524
  - 0.16029135702713113
  - 0.1165327646357314
  R:
  - 0.023657983752153656
  - 0.023657983752153656
  P:
  - 1.155383190482059
  - 12.325573808638161
  - 2.0
  - 2.0
  terminal_coeff: 257116.89698754653
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 1
  rollout_unroll: 0
  seed: 100
  lambda: 11.985338067106428
detector:
  name: call_gap
  threshold: 0.009706851823890528
warm_start:
  name: zero
  policy: null
  vmax: null
