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
  ess_target: 13.093287269704227
  alpha: 1.0
  sigma:
  - 0.3902490155072329
  - 0.3902490155072329
  Q:
  - 14.34905312727535
  - 0.5356223310077489
  - 0.027386715327981603
  - 0.07746105289707965
  R:
  - 0.0251632313099586
  - 0.0251632313099586
  P:
  - 3.5843913215255303
  - 2.7983668459366595
  - 2.0
  - 2.0
  terminal_coeff: 166356.92914747683
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 2
  rollout_unroll: 0
  seed: 101
  lambda: 50.0
detector:
  name: call_gap
  threshold: 0.0443891818365158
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
  enter: 0.5712924342425132
  leave: 2.0
  while_active: plan
