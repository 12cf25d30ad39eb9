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
  ess_target: 13.600910881745156
  alpha: 1.0
  sigma:
  - 0.5429810017064594
  - 0.5429810017064594
  Q:
  - 11.647147072493325
  - 0.5556478336191167
  - 0.057265412979945134
  - 0.13264485876572615
  R:
  - 0.03526560989622133
  - 0.03526560989622133
  P:
  - 1.262456893827355
  - 2.8285708312256164
  - 2.0
  - 2.0
  terminal_coeff: 319916.23654652695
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
  threshold: 0.05047676022993393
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
  enter: 0.5531231349143028
  leave: 2.0
  while_active: plan
