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
  - 0.21019768546261525
  - 0.21019768546261525
  Q:
  - 22.296980410881687
  - 1.344501205500765
  - 0.10898748311634146
  - 0.28890543394810364
  R:
  - 0.06630482704308555
  - 0.06630482704308555
  P:
  - 3.3808937003183703
  - 2.9391550488982734
  - 2.0
  - 2.0
  terminal_coeff: 2138321.559869898
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 1
  rollout_unroll: 0
  seed: 100
  lambda: 320.2344055461427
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
  enter: 0.5723220299710191
  leave: 2.0
  while_active: plan
