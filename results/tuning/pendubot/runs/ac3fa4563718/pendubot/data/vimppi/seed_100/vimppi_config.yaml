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
  horizon: 16
  mppi_dt: 0.03
  ess_target: 24.726650032127463
  alpha: 1.0
  sigma:
  - 0.4556192728867249
  - 0.4556192728867249
  Q:
  - 6.23362836595141
  - 0.5508471673341012
  - 0.03337857372485649
  - 0.32593596205629494
  R:
  - 0.034578787063231545
  - 0.034578787063231545
  P:
  - 5.535445301042366
  - 1.9470762338710588
  - 2.0
  - 2.0
  terminal_coeff: 29213.24177727436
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
  threshold: 0.08513466073731796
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
  enter: 0.3223316235171483
  leave: 2.0
  while_active: plan
