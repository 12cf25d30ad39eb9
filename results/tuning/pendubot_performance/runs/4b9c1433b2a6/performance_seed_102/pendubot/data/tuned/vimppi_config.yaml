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
  samples: 1024
  horizon: 24
  mppi_dt: 0.02
  alpha: 1.0
  sigma:
  - 0.0886024918610061
  - 0.0886024918610061
  Q:
  - 26.862498788763055
  - 1.2003705724129543
  - 0.18323710339672397
  - 0.16484431360163723
  R:
  - 0.3991706930789278
  - 0.3991706930789278
  P:
  - 6.2655816254339065
  - 11.499650404016695
  - 2.0
  - 2.0
  terminal_coeff: 13770.833090870667
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 3
  rollout_unroll: 0
  seed: 102
  lambda: 2543.607141618626
detector:
  name: call_gap
  threshold: 0.02
warm_start:
  name: zero
  policy: null
  vmax: null
stabilizer:
  name: none
  lqr_Q:
  - 1.0
  - 1.0
  - 0.1
  - 0.1
  lqr_R: 1.0
  enter: 1.0
  leave: 2.0
  while_active: skip
