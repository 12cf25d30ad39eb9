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
  ess_target: 4.0129631339802465
  alpha: 1.0
  sigma:
  - 0.18477860818964684
  - 0.18477860818964684
  Q:
  - 10.036213307599006
  - 1.1874526029169623
  - 0.1573274065616545
  - 0.13393082175895993
  R:
  - 0.19394657895965067
  - 0.19394657895965067
  P:
  - 5.0642449106817224
  - 4.7746100840499714
  - 2.0
  - 2.0
  terminal_coeff: 397794.7854714022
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
  threshold: 0.060894826841544
warm_start:
  name: zero
  policy: null
  vmax: null
