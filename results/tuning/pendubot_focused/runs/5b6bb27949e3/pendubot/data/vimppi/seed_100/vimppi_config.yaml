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
  horizon: 32
  mppi_dt: 0.015
  alpha: 1.0
  sigma:
  - 0.3346290496205012
  - 0.3346290496205012
  Q:
  - 21.139852029316504
  - 0.4236324919451381
  - 0.1390022341918177
  - 0.2191773580068959
  R:
  - 0.07284132512734762
  - 0.07284132512734762
  P:
  - 1.6319789867213585
  - 3.4600335612689586
  - 2.0
  - 2.0
  terminal_coeff: 333345.03633004584
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 1
  rollout_unroll: 0
  seed: 100
  lambda: 14.6378019030766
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
  enter: 0.4321652151440616
  leave: 2.0
  while_active: plan
