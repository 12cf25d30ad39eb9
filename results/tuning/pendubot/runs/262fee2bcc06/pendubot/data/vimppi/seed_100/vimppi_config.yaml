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
  horizon: 16
  mppi_dt: 0.03
  ess_target: 6.454817655966606
  alpha: 1.0
  sigma:
  - 0.39933385067970656
  - 0.39933385067970656
  Q:
  - 2.2366324800612634
  - 0.5528115451016464
  - 0.06684405356106202
  - 0.1796813163942979
  R:
  - 0.039223728016074884
  - 0.039223728016074884
  P:
  - 4.3382031922936495
  - 2.7308447640982605
  - 2.0
  - 2.0
  terminal_coeff: 13991.101856528134
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 1
  rollout_unroll: 0
  seed: 100
  lambda: 50.0
detector:
  name: call_gap
  threshold: 0.09815027440398043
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
  enter: 0.5059882589477468
  leave: 2.0
  while_active: plan
