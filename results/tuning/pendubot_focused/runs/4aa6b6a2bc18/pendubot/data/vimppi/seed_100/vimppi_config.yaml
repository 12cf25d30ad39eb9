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
  - 0.3178124830316106
  - 0.3178124830316106
  Q:
  - 20.52309209353553
  - 2.3353994359820054
  - 0.16987863646908855
  - 0.2526056730449778
  R:
  - 0.010906908588067619
  - 0.010906908588067619
  P:
  - 1.8200107973447184
  - 3.145134818411418
  - 2.0
  - 2.0
  terminal_coeff: 5600679.619282315
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 1
  rollout_unroll: 0
  seed: 100
  lambda: 133.92274001978043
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
  enter: 0.818790244711601
  leave: 2.0
  while_active: plan
