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
  ess_target: 115.50436463329382
  alpha: 1.0
  sigma:
  - 0.12834200605265672
  - 0.12834200605265672
  Q:
  - 14.915815181389835
  - 0.7418898115169924
  - 0.1275324213169573
  - 0.1960184069909269
  R:
  - 0.15116186820336933
  - 0.15116186820336933
  P:
  - 6.9039754828516084
  - 4.582810682205844
  - 2.0
  - 2.0
  terminal_coeff: 4459218.972014579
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
  threshold: 0.06750666373259062
warm_start:
  name: zero
  policy: null
  vmax: null
