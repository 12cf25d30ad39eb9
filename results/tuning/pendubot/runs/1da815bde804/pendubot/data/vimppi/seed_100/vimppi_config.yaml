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
  mppi_dt: 0.01
  ess_target: 40.461464971101655
  alpha: 1.0
  sigma:
  - 0.5408793419448006
  - 0.5408793419448006
  Q:
  - 8.125850933042974
  - 0.5266825448581504
  - 0.05006249611912312
  - 0.3588876333325212
  R:
  - 0.026565134115553588
  - 0.026565134115553588
  P:
  - 5.101953192847692
  - 1.0471073268020963
  - 2.0
  - 2.0
  terminal_coeff: 47107.083965808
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
  threshold: 0.04863998155564216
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
  enter: 1.0536869172195382
  leave: 2.0
  while_active: plan
