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
  horizon: 24
  mppi_dt: 0.015
  ess_target: 8.710467551032112
  alpha: 1.0
  sigma:
  - 0.18115134177729583
  - 0.18115134177729583
  Q:
  - 15.540305499554
  - 0.9077992029262937
  - 0.35548696962319176
  - 0.09409811362445493
  R:
  - 0.26806319359219233
  - 0.26806319359219233
  P:
  - 8.721618112133765
  - 4.60272574851283
  - 2.0
  - 2.0
  terminal_coeff: 331891.473078836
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
  threshold: 0.04721129902757534
warm_start:
  name: zero
  policy: null
  vmax: null
