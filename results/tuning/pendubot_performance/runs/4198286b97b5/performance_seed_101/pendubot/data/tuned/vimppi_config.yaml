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
  mppi_dt: 0.025
  alpha: 1.0
  sigma:
  - 0.03144060084199798
  - 0.03144060084199798
  Q:
  - 30.95971142473028
  - 2.0747372212979815
  - 0.0413859910123835
  - 0.023904332309207323
  R:
  - 0.8915507483909595
  - 0.8915507483909595
  P:
  - 2.6972369850292384
  - 5.0839187160701
  - 2.0
  - 2.0
  terminal_coeff: 10720.406077773774
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 4
  rollout_unroll: 0
  seed: 101
  lambda: 33.932714665945014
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
  enter: 0.34004887458023636
  leave: 2.0
  while_active: skip
