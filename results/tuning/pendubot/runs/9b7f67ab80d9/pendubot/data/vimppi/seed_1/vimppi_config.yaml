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
  horizon: 12
  mppi_dt: 0.03
  ess_target: 18.29030930381357
  alpha: 1.0
  sigma:
  - 0.5861079961711204
  - 0.5861079961711204
  Q:
  - 2.777681966646959
  - 0.3917663856321237
  - 0.03361483814665722
  - 0.16369531645246002
  R:
  - 0.04519771306320705
  - 0.04519771306320705
  P:
  - 4.48615718108965
  - 2.196303300458235
  - 2.0
  - 2.0
  terminal_coeff: 29985.324349454386
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 1
  rollout_unroll: 0
  seed: 1
  lambda: 50.0
detector:
  name: call_gap
  threshold: 0.08644029442875435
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
  enter: 0.5789239641162958
  leave: 2.0
  while_active: plan
