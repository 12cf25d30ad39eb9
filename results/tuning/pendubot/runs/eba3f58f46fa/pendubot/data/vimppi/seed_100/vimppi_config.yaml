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
  mppi_dt: 0.025
  ess_target: 66.23664928798249
  alpha: 1.0
  sigma:
  - 0.16390130389600055
  - 0.16390130389600055
  Q:
  - 6.149465861478092
  - 0.7910635368888318
  - 0.03877081375795384
  - 0.1322546887569089
  R:
  - 0.11785526170990715
  - 0.11785526170990715
  P:
  - 4.426711045934112
  - 2.1883558033564134
  - 2.0
  - 2.0
  terminal_coeff: 19306.896341323256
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
  threshold: 0.05445064090032799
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
  enter: 0.5139970253744675
  leave: 2.0
  while_active: plan
