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
  mppi_dt: 0.025
  alpha: 1.0
  sigma:
  - 0.05126012564416895
  - 0.05126012564416895
  Q:
  - 10.329343656808856
  - 0.3180663001085585
  - 1.0101935888799702
  - 0.03771034589185575
  R:
  - 11.30225978441683
  - 11.30225978441683
  P:
  - 3.0378536796559725
  - 15.505140567101565
  - 2.0
  - 2.0
  terminal_coeff: 53405.779903767085
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 5
  rollout_unroll: 0
  seed: 101
  lambda: 21.5419700434506
detector:
  name: call_gap
  threshold: 0.02
warm_start:
  name: zero
  policy: null
  vmax: null
stabilizer:
  name: lqr
  lqr_Q:
  - 1.0
  - 1.0
  - 0.1
  - 0.1
  lqr_R: 1.0
  enter: 0.39589377482777616
  leave: 2.0
  while_active: skip
