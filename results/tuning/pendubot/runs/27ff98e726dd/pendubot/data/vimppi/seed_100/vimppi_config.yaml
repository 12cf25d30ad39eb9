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
  horizon: 20
  mppi_dt: 0.015
  ess_target: 44.22344556999598
  alpha: 1.0
  sigma:
  - 0.4001365932477867
  - 0.4001365932477867
  Q:
  - 6.73892839261135
  - 0.6375489671457163
  - 0.09220819523501506
  - 0.2154206873034705
  R:
  - 0.04687535829355344
  - 0.04687535829355344
  P:
  - 11.091977588208
  - 1.1761831818113082
  - 2.0
  - 2.0
  terminal_coeff: 579128.4580847233
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 4
  rollout_unroll: 0
  seed: 100
  lambda: 50.0
detector:
  name: call_gap
  threshold: 0.03179131918542346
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
  enter: 0.367556279454853
  leave: 2.0
  while_active: plan
estimator:
  delay: 0.0
  velocity_filter: observer
  velocity_gain: 1.0
  reset_gap: 0.02
  delay_estimate: false
  delay_max: 0.05
  delay_step: 0.002
  delay_memory: 1.0
