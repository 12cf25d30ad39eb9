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
  - 0.1430905843830721
  - 0.1430905843830721
  Q:
  - 9.451966011033468
  - 1.3263164281742332
  - 0.06749665360520683
  - 0.21648934953806998
  R:
  - 0.1060619912915811
  - 0.1060619912915811
  P:
  - 6.763634499969621
  - 3.4248177357285665
  - 2.0
  - 2.0
  terminal_coeff: 957266.8377154768
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 4
  rollout_unroll: 0
  seed: 101
  lambda: 4281.614050992217
detector:
  name: call_gap
  threshold: 0.05504110744638419
warm_start:
  name: zero
  policy: null
  vmax: null
