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
  - 0.0885046465075673
  - 0.0885046465075673
  Q:
  - 5.292800561249594
  - 0.34049624930351585
  - 0.2494771372083514
  - 0.22956294088676568
  R:
  - 0.0788933041094234
  - 0.0788933041094234
  P:
  - 1.6510563599483326
  - 3.690671679002302
  - 2.0
  - 2.0
  terminal_coeff: 10427.34903988662
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 5
  rollout_unroll: 0
  seed: 100
  lambda: 64.43124607905129
detector:
  name: call_gap
  threshold: 0.03135701235629322
warm_start:
  name: zero
  policy: null
  vmax: null
