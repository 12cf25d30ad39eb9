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
  ess_target: 114.73649562782356
  alpha: 1.0
  sigma:
  - 0.24375274855308346
  - 0.24375274855308346
  Q:
  - 7.832274485846882
  - 0.6612555845456417
  - 0.1789206530690779
  - 0.28103391347296086
  R:
  - 0.023852052885887744
  - 0.023852052885887744
  P:
  - 1.4513581714132084
  - 7.769718389783893
  - 2.0
  - 2.0
  terminal_coeff: 23145.655742090734
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 5
  rollout_unroll: 0
  seed: 100
  lambda: 50.0
detector:
  name: call_gap
  threshold: 0.015557087134870213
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
  enter: 1.457020142305626
  leave: 2.0
  while_active: plan
