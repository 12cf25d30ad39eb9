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
  horizon: 32
  mppi_dt: 0.015
  alpha: 1.0
  sigma:
  - 0.3140307546084043
  - 0.3140307546084043
  Q:
  - 20.850816621236874
  - 0.9385210945691779
  - 0.22126132747884703
  - 0.2214102013563026
  R:
  - 0.05758855954768671
  - 0.05758855954768671
  P:
  - 3.047119677252377
  - 1.900189314797032
  - 2.0
  - 2.0
  terminal_coeff: 889085.9755161732
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 1
  rollout_unroll: 0
  seed: 100
  lambda: 17.36637632640764
detector:
  name: call_gap
  threshold: 0.02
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
  enter: 0.8756609277871836
  leave: 2.0
  while_active: plan
