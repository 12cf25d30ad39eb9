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
  - 0.2909542414670728
  - 0.2909542414670728
  Q:
  - 6.126818613451658
  - 1.0504452301831535
  - 0.0673708234313665
  - 0.06462224039367298
  R:
  - 0.13860804877578034
  - 0.13860804877578034
  P:
  - 7.284190918323307
  - 5.439395592049763
  - 2.0
  - 2.0
  terminal_coeff: 1721502.1650637726
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 1
  rollout_unroll: 0
  seed: 100
  lambda: 41.4228099730396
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
  enter: 0.2904756997983494
  leave: 2.0
  while_active: plan
