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
  mppi_dt: 0.015
  ess_target: 7.2434858375964
  alpha: 1.0
  sigma:
  - 0.39777141564083573
  - 0.39777141564083573
  Q:
  - 8.443115452356063
  - 0.7001150116721058
  - 0.03360363736028356
  - 0.315442873678162
  R:
  - 0.0498436564778703
  - 0.0498436564778703
  P:
  - 5.954428549804873
  - 2.6113841497311068
  - 2.0
  - 2.0
  terminal_coeff: 497796.8639832111
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 5
  rollout_unroll: 0
  seed: 100
  lambda: 50.0
detector:
  name: call_gap
  threshold: 0.06899882135086578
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
  enter: 0.4489245856396611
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
