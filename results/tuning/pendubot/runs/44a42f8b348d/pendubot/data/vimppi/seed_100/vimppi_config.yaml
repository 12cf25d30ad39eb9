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
  horizon: 16
  mppi_dt: 0.03
  ess_target: 13.565402911382698
  alpha: 1.0
  sigma:
  - 0.5174576880446967
  - 0.5174576880446967
  Q:
  - 7.434109610541633
  - 0.40381730666700955
  - 0.020417857798924802
  - 0.2647731471930352
  R:
  - 0.0635193527698064
  - 0.0635193527698064
  P:
  - 3.804471071884388
  - 1.2598488102657113
  - 2.0
  - 2.0
  terminal_coeff: 80184.41274561481
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 2
  rollout_unroll: 0
  seed: 100
  lambda: 50.0
detector:
  name: call_gap
  threshold: 0.05405786660259631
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
  enter: 0.6209848393644757
  leave: 2.0
  while_active: plan
