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
  horizon: 28
  mppi_dt: 0.015
  alpha: 1.0
  sigma:
  - 0.15901660781630422
  - 0.15901660781630422
  Q:
  - 16.002834263813494
  - 2.421329363659942
  - 0.08039068851477693
  - 0.09190186564971946
  R:
  - 0.04195676929207965
  - 0.04195676929207965
  P:
  - 1.8497676141752952
  - 1.5874585838925492
  - 2.0
  - 2.0
  terminal_coeff: 7524859.975310308
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 2
  rollout_unroll: 0
  seed: 100
  lambda: 131.87761961673746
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
  enter: 1.4990883901056093
  leave: 2.0
  while_active: plan
