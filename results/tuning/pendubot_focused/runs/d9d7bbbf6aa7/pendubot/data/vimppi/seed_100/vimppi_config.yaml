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
  - 0.20092868521125223
  - 0.20092868521125223
  Q:
  - 14.38038555626532
  - 2.9426700478874888
  - 0.1165765358690163
  - 0.17439699628351443
  R:
  - 0.09309996103471774
  - 0.09309996103471774
  P:
  - 2.589764637570784
  - 4.276079374250654
  - 2.0
  - 2.0
  terminal_coeff: 580983.322827277
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 1
  rollout_unroll: 0
  seed: 100
  lambda: 12.998880420430625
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
  enter: 0.6701087728491999
  leave: 2.0
  while_active: plan
