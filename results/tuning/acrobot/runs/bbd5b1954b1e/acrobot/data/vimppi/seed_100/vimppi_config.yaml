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
  mppi_dt: 0.015
  ess_target: 13.787661380567977
  alpha: 1.0
  sigma:
  - 0.15425227620958226
  - 0.15425227620958226
  Q:
  - 13.660325214491557
  - 0.7479964847578213
  - 0.10092257081423912
  - 0.2080979620389604
  R:
  - 0.3150280973193622
  - 0.3150280973193622
  P:
  - 2.3508762638125305
  - 4.883668046469083
  - 2.0
  - 2.0
  terminal_coeff: 113566.02027834697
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
  threshold: 0.08651615336653548
warm_start:
  name: zero
  policy: null
  vmax: null
