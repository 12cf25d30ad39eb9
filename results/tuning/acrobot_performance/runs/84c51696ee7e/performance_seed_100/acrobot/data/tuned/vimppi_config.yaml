robot: acrobot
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
  mppi_dt: 0.025
  alpha: 1.0
  sigma:
  - 0.08080772354022668
  - 0.08080772354022668
  Q:
  - 28.029352064248034
  - 1.3615609132428903
  - 0.11748827492125326
  - 0.09771943470579637
  R:
  - 5.246496695061032
  - 5.246496695061032
  P:
  - 2.323833356511457
  - 23.571577216248514
  - 2.0
  - 2.0
  terminal_coeff: 5495.248365302573
  integrator: variational
  newton_steps: 1
  newton_tol: 0.0
  newton_guess: euler
  trig: poly
  smoothing_window: 2
  rollout_unroll: 0
  seed: 100
  lambda: 26900.671156825432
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
  enter: 0.5024895450587052
  leave: 2.0
  while_active: skip
