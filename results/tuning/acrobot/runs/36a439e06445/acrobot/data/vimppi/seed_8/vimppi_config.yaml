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
  alpha: 1.0
  sigma:
  - 0.0982996980308866
  - 0.0982996980308866
  Q:
  - 3.6262849785872096
  - 1.0218074038256284
  - 0.3118799035745477
  - 0.04774896304948263
  R:
  - 0.05562569503405993
  - 0.05562569503405993
  P:
  - 2.129554657798393
  - 11.449141370396
  - 2.0
  - 2.0
  terminal_coeff: 743466.7845077174
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 4
  rollout_unroll: 0
  seed: 8
  lambda: 162.15296911082618
detector:
  name: call_gap
  threshold: 0.009518375577176231
warm_start:
  name: zero
  policy: null
  vmax: null
