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
  horizon: 24
  mppi_dt: 0.015
  ess_target: 6.573977128014093
  alpha: 1.0
  sigma:
  - 0.5367019374189522
  - 0.5367019374189522
  Q:
  - 10.728589859999584
  - 0.7598056376783779
  - 0.04686653764208277
  - 0.2417476417254821
  R:
  - 0.08683619696206657
  - 0.08683619696206657
  P:
  - 6.232130795342979
  - 1.0623485116478117
  - 2.0
  - 2.0
  terminal_coeff: 712699.5609048589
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
  threshold: 0.006136635506422016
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
  enter: 0.36445965659459373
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
