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
  mppi_dt: 0.015
  alpha: 1.0
  sigma:
  - 0.1872241527420222
  - 0.1872241527420222
  Q:
  - 5.93571038289532
  - 1.7947248439147208
  - 0.1946732114685194
  - 0.030709018168889598
  R:
  - 0.04569551974729082
  - 0.04569551974729082
  P:
  - 5.216956939063827
  - 1.1673402793912937
  - 2.0
  - 2.0
  terminal_coeff: 2468910.361498281
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 3
  rollout_unroll: 0
  seed: 100
  lambda: 59.76122982547153
detector:
  name: call_gap
  threshold: 0.015011452145851435
warm_start:
  name: zero
  policy: null
  vmax: null
