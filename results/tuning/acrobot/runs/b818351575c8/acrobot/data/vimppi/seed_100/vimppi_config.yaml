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
  alpha: 1.0
  sigma:
  - 0.14975098947773458
  - 0.14975098947773458
  Q:
  - 4.122719937015876
  - 2.257744479907069
  - 0.08563850085661437
  - 0.3621426966274716
  R:
  - 0.04716299485482204
  - 0.04716299485482204
  P:
  - 2.933079780626918
  - 2.464916938460608
  - 2.0
  - 2.0
  terminal_coeff: 733745.4384075438
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 4
  rollout_unroll: 0
  seed: 100
  lambda: 5410.4861203931505
detector:
  name: call_gap
  threshold: 0.0966207524675696
warm_start:
  name: zero
  policy: null
  vmax: null
