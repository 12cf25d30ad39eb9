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
  ess_target: 4.003974159171913
  alpha: 1.0
  sigma:
  - 0.43522286876375166
  - 0.43522286876375166
  Q:
  - 7.757587177523617
  - 0.3277015280306064
  - 0.027656687421605243
  - 0.132926123107701
  R:
  - 0.02992251263339188
  - 0.02992251263339188
  P:
  - 3.4112924061459373
  - 1.4228989986373053
  - 2.0
  - 2.0
  terminal_coeff: 223691.36380563956
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 4
  rollout_unroll: 0
  seed: 100
  lambda: 50.0
detector:
  name: call_gap
  threshold: 0.05010129413268808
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
  enter: 0.4582882865070322
  leave: 2.0
  while_active: plan
