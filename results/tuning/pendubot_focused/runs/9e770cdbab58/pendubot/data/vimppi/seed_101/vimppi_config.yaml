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
  horizon: 32
  mppi_dt: 0.02
  alpha: 1.0
  sigma:
  - 0.15120318559306425
  - 0.15120318559306425
  Q:
  - 8.364976298322942
  - 0.9763266984464624
  - 0.13076156621497845
  - 0.13947258394428544
  R:
  - 0.024642110289503055
  - 0.024642110289503055
  P:
  - 2.5422681338927373
  - 10.74075313058434
  - 2.0
  - 2.0
  terminal_coeff: 654832.7716286618
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 4
  rollout_unroll: 0
  seed: 101
  lambda: 137.7360928149046
detector:
  name: call_gap
  threshold: 0.02
warm_start:
  name: zero
  policy: null
  vmax: null
