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
  - 0.2204647750396421
  - 0.2204647750396421
  Q:
  - 15.991004488812562
  - 2.611507602662295
  - 0.2255079075791976
  - 0.2573845044895889
  R:
  - 0.1149929443202706
  - 0.1149929443202706
  P:
  - 3.196119396230929
  - 4.768916237811058
  - 2.0
  - 2.0
  terminal_coeff: 3487338.1755442517
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 2
  rollout_unroll: 0
  seed: 101
  lambda: 21.89976236098291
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
  enter: 0.9954723566494009
  leave: 2.0
  while_active: plan
