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
  mppi_dt: 0.03
  ess_target: 19.420895626135767
  alpha: 1.0
  sigma:
  - 0.4030887603724678
  - 0.4030887603724678
  Q:
  - 11.43801070268501
  - 0.9725253961951353
  - 0.04108737290925559
  - 0.15404974485147738
  R:
  - 0.05741352920528298
  - 0.05741352920528298
  P:
  - 3.9103262734052353
  - 1.8437237261815551
  - 2.0
  - 2.0
  terminal_coeff: 117912.64123355008
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 3
  rollout_unroll: 0
  seed: 100
  lambda: 50.0
detector:
  name: call_gap
  threshold: 0.05858177425123832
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
  enter: 0.7247420747034629
  leave: 2.0
  while_active: plan
