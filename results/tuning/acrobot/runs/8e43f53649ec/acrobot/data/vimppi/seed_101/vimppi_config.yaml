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
  - 0.13629673952832602
  - 0.13629673952832602
  Q:
  - 2.064988273747113
  - 1.5858519659357742
  - 0.1291920541121711
  - 0.4161844766874624
  R:
  - 0.05815704769997409
  - 0.05815704769997409
  P:
  - 2.500928001796661
  - 3.5884442409092245
  - 2.0
  - 2.0
  terminal_coeff: 1697580.3132221806
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 4
  rollout_unroll: 0
  seed: 101
  lambda: 9299.244582823094
detector:
  name: call_gap
  threshold: 0.07357351581599209
warm_start:
  name: zero
  policy: null
  vmax: null
