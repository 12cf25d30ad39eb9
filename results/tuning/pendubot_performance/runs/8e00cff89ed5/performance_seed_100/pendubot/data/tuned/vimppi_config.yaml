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
  mppi_dt: 0.025
  alpha: 1.0
  sigma:
  - 0.08315916633510494
  - 0.08315916633510494
  Q:
  - 19.750681451665304
  - 0.6200234510093787
  - 0.04893086550984326
  - 0.0852997428299872
  R:
  - 12.929778776405215
  - 12.929778776405215
  P:
  - 1.812892057587065
  - 6.308476541579591
  - 2.0
  - 2.0
  terminal_coeff: 1015.0672634110971
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 5
  rollout_unroll: 0
  seed: 100
  lambda: 38563.26642713008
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
  enter: 0.7938024398549872
  leave: 2.0
  while_active: skip
