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
  - 0.14477087084904666
  - 0.14477087084904666
  Q:
  - 5.901842257148331
  - 1.1390535154651087
  - 0.0354350165049084
  - 0.06360411283495837
  R:
  - 0.025183341830608656
  - 0.025183341830608656
  P:
  - 1.4658965466246325
  - 7.715465579776902
  - 2.0
  - 2.0
  terminal_coeff: 59253.7832116692
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 3
  rollout_unroll: 0
  seed: 100
  lambda: 34220.37354317379
detector:
  name: call_gap
  threshold: 0.0326071585766269
warm_start:
  name: zero
  policy: null
  vmax: null
