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
  mppi_dt: 0.015
  alpha: 1.0
  sigma:
  - 0.3204735509487073
  - 0.3204735509487073
  Q:
  - 9.207797951847809
  - 0.7228959969171688
  - 0.05304422328725638
  - 0.22780714784060566
  R:
  - 0.07765215458369694
  - 0.07765215458369694
  P:
  - 1.5505631685703205
  - 1.5116031807596817
  - 2.0
  - 2.0
  terminal_coeff: 2745862.4278500313
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 1
  rollout_unroll: 0
  seed: 100
  lambda: 6188.741667508705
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
  enter: 0.7161243942157666
  leave: 2.0
  while_active: plan
