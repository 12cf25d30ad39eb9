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
  horizon: 24
  mppi_dt: 0.02
  alpha: 1.0
  sigma:
  - 0.10192232962197433
  - 0.10192232962197433
  Q:
  - 5.1881942251390365
  - 0.2930921752473826
  - 0.05566105122262294
  - 0.07588305549628147
  R:
  - 0.02458693240563192
  - 0.02458693240563192
  P:
  - 9.290401444527177
  - 6.195478323261559
  - 2.0
  - 2.0
  terminal_coeff: 62541.52586876401
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 1
  rollout_unroll: 0
  seed: 100
  lambda: 67.63910535173814
detector:
  name: call_gap
  threshold: 0.05715735757907955
warm_start:
  name: zero
  policy: null
  vmax: null
