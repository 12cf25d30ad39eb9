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
  - 0.133970966240316
  - 0.133970966240316
  Q:
  - 4.1931716578053235
  - 2.236042024346937
  - 0.11661417153530594
  - 0.39603354629596876
  R:
  - 0.16812772524642353
  - 0.16812772524642353
  P:
  - 7.297440888143909
  - 3.297804426408865
  - 2.0
  - 2.0
  terminal_coeff: 138069.28721666234
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 4
  rollout_unroll: 0
  seed: 100
  lambda: 1302.9270817515305
detector:
  name: call_gap
  threshold: 0.06756008640409433
warm_start:
  name: zero
  policy: null
  vmax: null
