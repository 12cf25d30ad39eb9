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
  ess_target: 119.51000678440691
  alpha: 1.0
  sigma:
  - 0.23072615457389803
  - 0.23072615457389803
  Q:
  - 3.5910970466048298
  - 2.5003318068817335
  - 0.47344796313442616
  - 0.08852481914201715
  R:
  - 0.3578503080091008
  - 0.3578503080091008
  P:
  - 7.4011013371696155
  - 1.2681523916016706
  - 2.0
  - 2.0
  terminal_coeff: 19726.191518230564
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
  threshold: 0.10916175135888948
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
  enter: 1.454460277683893
  leave: 2.0
  while_active: plan
