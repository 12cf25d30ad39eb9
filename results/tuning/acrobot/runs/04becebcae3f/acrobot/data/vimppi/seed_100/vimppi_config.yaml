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
  ess_target: 40.55583894616489
  alpha: 1.0
  sigma:
  - 0.10900803061793592
  - 0.10900803061793592
  Q:
  - 7.022854196283964
  - 1.7809383200139932
  - 0.19967589980931172
  - 0.05225812394932878
  R:
  - 0.22856751382453155
  - 0.22856751382453155
  P:
  - 6.364195581343531
  - 3.6847570383020476
  - 2.0
  - 2.0
  terminal_coeff: 176616.36859304752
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
  threshold: 0.04379423485166452
warm_start:
  name: zero
  policy: null
  vmax: null
