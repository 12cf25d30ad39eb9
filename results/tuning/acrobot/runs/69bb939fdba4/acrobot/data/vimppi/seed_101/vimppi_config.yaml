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
  mppi_dt: 0.02
  alpha: 1.0
  sigma:
  - 0.21755870980362021
  - 0.21755870980362021
  Q:
  - 6.2615464244223915
  - 0.8268602930687889
  - 0.42077209228414875
  - 0.22102445825845607
  R:
  - 0.06177241514654252
  - 0.06177241514654252
  P:
  - 4.336255850721269
  - 1.0405075373469135
  - 2.0
  - 2.0
  terminal_coeff: 1817070.317223497
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 4
  rollout_unroll: 0
  seed: 101
  lambda: 12566.360917077094
detector:
  name: call_gap
  threshold: 0.09550115112446522
warm_start:
  name: zero
  policy: null
  vmax: null
