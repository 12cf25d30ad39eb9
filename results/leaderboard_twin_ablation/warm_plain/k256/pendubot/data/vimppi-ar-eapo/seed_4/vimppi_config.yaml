robot: pendubot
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
  samples: 256
  horizon: 20
  mppi_dt: 0.02
  alpha: 1.0
  sigma:
  - 0.2
  - 0.2
  Q:
  - 10.0
  - 1.0
  - 0.1
  - 0.1
  R:
  - 0.1
  - 0.1
  P:
  - 5.0
  - 5.0
  - 2.0
  - 2.0
  terminal_coeff: 1000000.0
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 1
  rollout_unroll: 0
  codegen: fast
  seed: 4
  lambda: 50.0
detector:
  name: call_gap
  threshold: 0.02
warm_start:
  name: ar_eapo
  policy: pendubot_twin
  vmax: null
