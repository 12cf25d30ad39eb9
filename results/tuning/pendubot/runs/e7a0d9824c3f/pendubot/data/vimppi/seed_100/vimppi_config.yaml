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
  mppi_dt: 0.02
  ess_target: 4.802679731347546
  alpha: 1.0
  sigma:
  - 0.5734720288796901
  - 0.5734720288796901
  Q:
  - 3.319617769636277
  - 0.3304619714386615
  - 0.025780139475555904
  - 0.18680879568508638
  R:
  - 0.08785176754095096
  - 0.08785176754095096
  P:
  - 2.4465592910111384
  - 2.714170553729078
  - 2.0
  - 2.0
  terminal_coeff: 10421.181669037318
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
  threshold: 0.08085244084120159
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
  enter: 0.3030634544859414
  leave: 2.0
  while_active: plan
