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
  alpha: 1.0
  sigma:
  - 0.14694662148806048
  - 0.14694662148806048
  Q:
  - 5.080054116515476
  - 3.578166423131987
  - 0.04283044438327762
  - 0.1843986525423503
  R:
  - 0.0716038530748398
  - 0.0716038530748398
  P:
  - 9.237662621108795
  - 2.9107641246875007
  - 2.0
  - 2.0
  terminal_coeff: 6069374.776971285
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 4
  rollout_unroll: 0
  seed: 100
  lambda: 5014.028665246621
detector:
  name: call_gap
  threshold: 0.06674985035235242
warm_start:
  name: zero
  policy: null
  vmax: null
