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
  mppi_dt: 0.01
  ess_target: 32.30794045266671
  alpha: 1.0
  sigma:
  - 0.23982593897259272
  - 0.23982593897259272
  Q:
  - 7.8212107680115075
  - 1.5993783676618296
  - 0.08179950311152079
  - 0.3529190911219515
  R:
  - 0.4448081371211455
  - 0.4448081371211455
  P:
  - 3.4358028860348435
  - 12.787454652400855
  - 2.0
  - 2.0
  terminal_coeff: 386086.627146055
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
  threshold: 0.09640142205016732
warm_start:
  name: zero
  policy: null
  vmax: null
estimator:
  delay: 0.0
  velocity_filter: observer
  velocity_gain: 1.0
  reset_gap: 0.02
  delay_estimate: false
  delay_max: 0.05
  delay_step: 0.002
  delay_memory: 1.0
