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
  - 0.29686609887459825
  - 0.29686609887459825
  Q:
  - 11.398982643211673
  - 2.286442315398412
  - 0.18415117042727225
  - 0.2861179235446324
  R:
  - 0.08128779947532526
  - 0.08128779947532526
  P:
  - 2.07854885801182
  - 2.657339902855704
  - 2.0
  - 2.0
  terminal_coeff: 9901436.035144107
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 2
  rollout_unroll: 0
  seed: 100
  lambda: 38.33524351311681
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
  enter: 0.9006616702509489
  leave: 2.0
  while_active: plan
