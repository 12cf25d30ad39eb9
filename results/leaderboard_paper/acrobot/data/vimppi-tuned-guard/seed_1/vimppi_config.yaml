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
  samples: 4096
  horizon: 28
  mppi_dt: 0.02
  alpha: 1.0
  sigma:
  - 0.18851577542704537
  - 0.18851577542704537
  Q:
  - 3.9948491371268005
  - 1.9236502086245975
  - 0.12339983377378246
  - 0.4799483394198825
  R:
  - 0.06993785530474927
  - 0.06993785530474927
  P:
  - 3.9200323140615687
  - 1.0333180408764675
  - 2.0
  - 2.0
  terminal_coeff: 3022024.7870132923
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 4
  rollout_unroll: 0
  seed: 1
  lambda: 7535.175124123605
detector:
  name: call_gap
  threshold: 0.04833421208126753
warm_start:
  name: zero
  policy: null
  vmax: null
spin_guard:
  energy: 8.0
  release: 4.0
  damping: 1.0
