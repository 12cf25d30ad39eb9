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
  - 0.16269695473371754
  - 0.16269695473371754
  Q:
  - 24.758824278798976
  - 0.8806150988491842
  - 0.053486199358782544
  - 0.062477995987306155
  R:
  - 0.25643452792077503
  - 0.25643452792077503
  P:
  - 6.429116087820508
  - 3.2195790072510557
  - 2.0
  - 2.0
  terminal_coeff: 786778.0944516612
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 4
  rollout_unroll: 0
  seed: 101
  lambda: 6.601817796792701
detector:
  name: call_gap
  threshold: 0.06634095817941091
warm_start:
  name: zero
  policy: null
  vmax: null
