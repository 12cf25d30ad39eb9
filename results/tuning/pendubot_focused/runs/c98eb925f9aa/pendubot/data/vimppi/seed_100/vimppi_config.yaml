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
  - 0.13653587396369216
  - 0.13653587396369216
  Q:
  - 22.828000071510317
  - 1.518011102778171
  - 0.2638066333171559
  - 0.1428111190111889
  R:
  - 0.04708352196885909
  - 0.04708352196885909
  P:
  - 1.5362184763600095
  - 2.0351188025846665
  - 2.0
  - 2.0
  terminal_coeff: 806363.8206119942
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 1
  rollout_unroll: 0
  seed: 100
  lambda: 11.428611342661975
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
  enter: 0.6675286945094656
  leave: 2.0
  while_active: plan
