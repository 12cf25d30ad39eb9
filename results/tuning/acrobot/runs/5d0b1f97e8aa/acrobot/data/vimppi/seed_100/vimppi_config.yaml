robot: acrobot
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
  - 0.22449871038126118
  - 0.22449871038126118
  Q:
  - 2.976923454439567
  - 0.49255192437047346
  - 0.06965687288966359
  - 0.04288255404400641
  R:
  - 0.420055120774165
  - 0.420055120774165
  P:
  - 7.350310358228797
  - 6.096814383436187
  - 2.0
  - 2.0
  terminal_coeff: 935549.0452791643
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 5
  rollout_unroll: 0
  seed: 100
  lambda: 5.148534500504343
detector:
  name: call_gap
  threshold: 0.07661334439335916
warm_start:
  name: zero
  policy: null
  vmax: null
