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
  ess_target: 11.724884525956005
  alpha: 1.0
  sigma:
  - 0.24950563140440396
  - 0.24950563140440396
  Q:
  - 4.671128132017724
  - 0.46134332044660903
  - 0.12490887481562828
  - 0.28479017800519046
  R:
  - 0.10334151955237378
  - 0.10334151955237378
  P:
  - 14.554613134019815
  - 2.645484312711065
  - 2.0
  - 2.0
  terminal_coeff: 334510.4539539587
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 3
  rollout_unroll: 0
  seed: 100
  lambda: 50.0
detector:
  name: call_gap
  threshold: 0.00582924679636422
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
  enter: 0.7642992765114192
  leave: 2.0
  while_active: plan
