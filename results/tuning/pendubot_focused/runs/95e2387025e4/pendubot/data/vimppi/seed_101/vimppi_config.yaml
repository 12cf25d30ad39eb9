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
  mppi_dt: 0.02
  alpha: 1.0
  sigma:
  - 0.7256311570249867
  - 0.7256311570249867
  Q:
  - 14.872814838969147
  - 0.5515754516681765
  - 0.03259116785218262
  - 0.2259438856481766
  R:
  - 0.1827359358568485
  - 0.1827359358568485
  P:
  - 1.6827036584123347
  - 10.33211632568457
  - 2.0
  - 2.0
  terminal_coeff: 149801.1667117685
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 2
  rollout_unroll: 0
  seed: 101
  lambda: 23.42342337914754
detector:
  name: call_gap
  threshold: 0.02
warm_start:
  name: zero
  policy: null
  vmax: null
