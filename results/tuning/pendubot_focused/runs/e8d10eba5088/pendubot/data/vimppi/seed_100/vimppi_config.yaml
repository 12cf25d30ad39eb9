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
  horizon: 28
  mppi_dt: 0.015
  alpha: 1.0
  sigma:
  - 0.1875088223064319
  - 0.1875088223064319
  Q:
  - 18.654116281916934
  - 2.138736306827697
  - 0.15424760305871035
  - 0.10807319959339778
  R:
  - 0.07985883045480567
  - 0.07985883045480567
  P:
  - 2.5485458323117394
  - 3.671042946589986
  - 2.0
  - 2.0
  terminal_coeff: 3254680.89922624
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 2
  rollout_unroll: 0
  seed: 100
  lambda: 16.93943558347892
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
  enter: 0.9110430818401292
  leave: 2.0
  while_active: plan
