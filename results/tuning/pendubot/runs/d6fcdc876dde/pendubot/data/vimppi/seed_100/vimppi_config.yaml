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
  horizon: 20
  mppi_dt: 0.03
  ess_target: 25.709974319981804
  alpha: 1.0
  sigma:
  - 0.4542197839501283
  - 0.4542197839501283
  Q:
  - 31.419081105083784
  - 0.6247756535724471
  - 0.027407263884952394
  - 0.10669356209840791
  R:
  - 0.07377681641645349
  - 0.07377681641645349
  P:
  - 1.5690860089200807
  - 15.346566274938898
  - 2.0
  - 2.0
  terminal_coeff: 2957965.2190833394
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
  threshold: 0.03689945994225652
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
  enter: 0.6600638046320105
  leave: 2.0
  while_active: plan
