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
  horizon: 12
  mppi_dt: 0.01
  ess_target: 16.87000712390125
  alpha: 1.0
  sigma:
  - 0.41652106160101326
  - 0.41652106160101326
  Q:
  - 3.2222408933576956
  - 0.40319161475596077
  - 0.04541523959171733
  - 0.2988433160423625
  R:
  - 0.07784840811943618
  - 0.07784840811943618
  P:
  - 5.61243926382739
  - 2.309202380511611
  - 2.0
  - 2.0
  terminal_coeff: 47746.0837326275
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 2
  rollout_unroll: 0
  seed: 100
  lambda: 50.0
detector:
  name: call_gap
  threshold: 0.04125889907499114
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
  enter: 1.0166754228605843
  leave: 2.0
  while_active: plan
