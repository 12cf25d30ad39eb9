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
  horizon: 12
  mppi_dt: 0.03
  alpha: 1.0
  sigma:
  - 0.481974449356176
  - 0.481974449356176
  Q:
  - 3.445508692361051
  - 0.4948226435539434
  - 0.06021899524927981
  - 0.15461749834864946
  R:
  - 0.045278570258804655
  - 0.045278570258804655
  P:
  - 5.768258734343674
  - 1.7213478822773896
  - 2.0
  - 2.0
  terminal_coeff: 119798.92541206481
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 2
  rollout_unroll: 0
  seed: 100
  lambda: 27190.58466872996
detector:
  name: call_gap
  threshold: 0.07701182003915841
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
  enter: 0.345839846820197
  leave: 2.0
  while_active: plan
