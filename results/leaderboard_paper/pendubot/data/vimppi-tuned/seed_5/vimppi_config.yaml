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
  samples: 4096
  horizon: 28
  mppi_dt: 0.015
  alpha: 1.0
  sigma:
  - 0.35032199412632636
  - 0.35032199412632636
  Q:
  - 17.906996849391295
  - 1.6899959724634963
  - 0.18684233207624548
  - 0.18993537714533576
  R:
  - 0.020579171157927515
  - 0.020579171157927515
  P:
  - 4.340725771975141
  - 2.996370583859092
  - 2.0
  - 2.0
  terminal_coeff: 1623663.6616069167
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 1
  rollout_unroll: 0
  seed: 5
  lambda: 15.099541224734574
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
  enter: 0.8474767312312548
  leave: 2.0
  while_active: plan
