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
  horizon: 28
  mppi_dt: 0.03
  ess_target: 5.687793431769668
  alpha: 1.0
  sigma:
  - 0.1019342021845571
  - 0.1019342021845571
  Q:
  - 2.0210464707033458
  - 1.0279536991239482
  - 0.058709462451251644
  - 0.3551886210009881
  R:
  - 0.021795450567113975
  - 0.021795450567113975
  P:
  - 2.116694387171699
  - 1.0203515937268055
  - 2.0
  - 2.0
  terminal_coeff: 13176.14525966617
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
  threshold: 0.027218118661726166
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
  enter: 0.8614218747776841
  leave: 2.0
  while_active: plan
