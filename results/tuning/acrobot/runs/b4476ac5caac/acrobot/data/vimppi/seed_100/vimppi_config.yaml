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
  horizon: 28
  mppi_dt: 0.015
  ess_target: 28.76063578013348
  alpha: 1.0
  sigma:
  - 0.14186010753676126
  - 0.14186010753676126
  Q:
  - 17.890327681116023
  - 0.8568450856410914
  - 0.13054377080213533
  - 0.09904208962648899
  R:
  - 0.21366202137286436
  - 0.21366202137286436
  P:
  - 6.155437251089944
  - 5.064704494400292
  - 2.0
  - 2.0
  terminal_coeff: 1105526.3575701306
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
  threshold: 0.02472927806977633
warm_start:
  name: zero
  policy: null
  vmax: null
