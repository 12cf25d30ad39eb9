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
  ess_target: 8.511339780412776
  alpha: 1.0
  sigma:
  - 0.35128521950593744
  - 0.35128521950593744
  Q:
  - 2.449288544800013
  - 0.8797322386930001
  - 0.035185812008442216
  - 0.15260098364500255
  R:
  - 0.11724168085074035
  - 0.11724168085074035
  P:
  - 3.6830616526621465
  - 1.80917155338726
  - 2.0
  - 2.0
  terminal_coeff: 702220.987334662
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
  threshold: 0.04307194730045222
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
  enter: 0.3872373522320486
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
