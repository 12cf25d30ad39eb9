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
  - 0.24984041626512388
  - 0.24984041626512388
  Q:
  - 22.572329057553418
  - 2.0483014775270756
  - 0.17667269481511189
  - 0.21168766354370389
  R:
  - 0.0651634851836916
  - 0.0651634851836916
  P:
  - 2.1096621902543995
  - 3.175582063273671
  - 2.0
  - 2.0
  terminal_coeff: 2114478.7662895443
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 1
  rollout_unroll: 0
  seed: 102
  lambda: 10.666757948990714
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
  enter: 1.1565140828992444
  leave: 2.0
  while_active: plan
