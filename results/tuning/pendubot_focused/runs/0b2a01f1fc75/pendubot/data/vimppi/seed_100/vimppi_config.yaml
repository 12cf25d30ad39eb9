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
  - 0.29071978028868134
  - 0.29071978028868134
  Q:
  - 6.133193087821409
  - 1.3280312222387878
  - 0.12069488035505982
  - 0.049391531834978325
  R:
  - 0.07366037645961863
  - 0.07366037645961863
  P:
  - 2.272609988603885
  - 3.1600762300230065
  - 2.0
  - 2.0
  terminal_coeff: 882814.2197197401
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 1
  rollout_unroll: 0
  seed: 100
  lambda: 13.24466244991999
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
  enter: 0.25680950379786766
  leave: 2.0
  while_active: plan
