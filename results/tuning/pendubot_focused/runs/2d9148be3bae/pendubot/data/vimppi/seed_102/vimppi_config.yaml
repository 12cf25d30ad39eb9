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
  - 0.19508582371854952
  - 0.19508582371854952
  Q:
  - 24.588792448057625
  - 1.0248643420061307
  - 0.19941196600605132
  - 0.1381295437773109
  R:
  - 0.0879833113152106
  - 0.0879833113152106
  P:
  - 1.7549333697867155
  - 5.0278041462346295
  - 2.0
  - 2.0
  terminal_coeff: 1630364.7141586284
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 2
  rollout_unroll: 0
  seed: 102
  lambda: 26.1936598621533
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
  enter: 1.0288262937836965
  leave: 2.0
  while_active: plan
