# A focused search space for VIMPPI on the pendubot (scripts/tune.py; format:
# vimppi_controller/tuning/space.py): Table I's MPPI knobs in ranges around Table I
# (configs/pendubot.yaml), fixed temperature, and the LQR stabiliser near the top.
# Why narrower than vimppi_pendubot.yaml: its 30-trial study (results/tuning/pendubot/)
# settled on short-horizon adaptive-temperature configs, pruned 26 trials after one
# seed and found nothing above Table I; the acrobot's study gave the detector, the
# observer and the temperature rule no importance for uptime. Meant to be run with
# --enqueue-base (Table I is the first trial). The fixed overrides are the
# evaluation protocol (the leaderboard's 1024 samples), not tuned.
description: Table I's MPPI knobs around Table I, fixed temperature, optional LQR near the top
robot: pendubot
base: pendubot
fixed: [samples=1024]
params:
  mppi.lambda: {low: 10.0, high: 2.0e4, log: true}
  mppi.sigma: {low: 0.1, high: 0.8, log: true}            # [Nm], the actuated joint
  mppi.Q[0]: {low: 3.0, high: 30.0, log: true}            # q1 error
  mppi.Q[1]: {low: 0.3, high: 3.0, log: true}             # q1 + q2 error
  mppi.Q[2]: {low: 0.03, high: 0.3, log: true}            # dq1
  mppi.Q[3]: {low: 0.03, high: 0.3, log: true}            # dq2
  mppi.R: {low: 0.01, high: 0.3, log: true}               # a scalar fills both joints
  mppi.P[0]: {low: 1.5, high: 15.0, log: true}            # terminal q1
  mppi.P[1]: {low: 1.5, high: 15.0, log: true}            # terminal q1 + q2
  mppi.terminal_coeff: {low: 1.0e5, high: 1.0e7, log: true}
  mppi.horizon: {low: 16, high: 32, step: 4}
  mppi.mppi_dt: {choices: [0.015, 0.02, 0.025]}
  mppi.smoothing_window: {low: 1, high: 4}
  stabilizer.name: {choices: [none, lqr]}
  stabilizer.enter: {low: 0.25, high: 1.5, log: true, when: {stabilizer.name: lqr}}
