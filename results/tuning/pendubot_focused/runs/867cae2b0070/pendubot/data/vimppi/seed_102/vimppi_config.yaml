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
  mppi_dt: 0.02
  alpha: 1.0
  sigma:
  - 0.25967280982645485
  - 0.25967280982645485
  Q:
  - 12.765063790498663
  - 2.3386083956292283
  - 0.0534147438751374
  - 0.041000901599081346
  R:
  - 0.01976241094123004
  - 0.01976241094123004
  P:
  - 5.543301745710123
  - 8.527783974784013
  - 2.0
  - 2.0
  terminal_coeff: 256006.96305249407
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 4
  rollout_unroll: 0
  seed: 102
  lambda: 15561.299389356742
detector:
  name: call_gap
  threshold: 0.02
warm_start:
  name: zero
  policy: null
  vmax: null
