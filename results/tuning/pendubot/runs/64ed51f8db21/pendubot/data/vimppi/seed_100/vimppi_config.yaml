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
  horizon: 20
  mppi_dt: 0.03
  ess_target: 9.727664344049956
  alpha: 1.0
  sigma:
  - 0.5006106530490477
  - 0.5006106530490477
  Q:
  - 2.4225993332067097
  - 0.476355212403385
  - 0.03473440942336003
  - 0.15178934609155584
  R:
  - 0.05251881443291685
  - 0.05251881443291685
  P:
  - 5.4605020884624285
  - 2.053555614932008
  - 2.0
  - 2.0
  terminal_coeff: 26898.85633565459
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 1
  rollout_unroll: 0
  seed: 100
  lambda: 50.0
detector:
  name: call_gap
  threshold: 0.029972349569363864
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
  enter: 0.6084900949531542
  leave: 2.0
  while_active: plan
