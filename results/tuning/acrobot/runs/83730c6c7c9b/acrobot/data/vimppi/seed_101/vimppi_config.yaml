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
  - 0.16970952449423102
  - 0.16970952449423102
  Q:
  - 11.575338369882274
  - 1.2463650401099218
  - 0.15401487766756622
  - 0.043550552266391
  R:
  - 0.1475042805939065
  - 0.1475042805939065
  P:
  - 15.816373355174894
  - 3.006816968795801
  - 2.0
  - 2.0
  terminal_coeff: 884655.828808966
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 2
  rollout_unroll: 0
  seed: 101
  lambda: 309.12179026321024
detector:
  name: call_gap
  threshold: 0.011718194765488521
warm_start:
  name: zero
  policy: null
  vmax: null
