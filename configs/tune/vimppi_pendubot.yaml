# Search space for VIMPPI on the pendubot (scripts/tune.py; format: vimppi_controller/tuning/space.py).
# Keys are the dotted config keys of --set; ranges are centred on Table I (configs/pendubot.yaml).
# The fixed overrides are the evaluation protocol (the leaderboard's 1024 samples), not tuned.
description: Table I's MPPI knobs, the temperature rule, the detector and the robustness levers
robot: pendubot
base: pendubot
fixed: [samples=1024]
params:
  temperature: {choices: [fixed, adaptive], virtual: true}
  mppi.lambda: {low: 5.0, high: 5.0e4, log: true, when: {temperature: fixed}}
  mppi.ess_target: {low: 4.0, high: 128.0, log: true, when: {temperature: adaptive}}
  mppi.sigma: {low: 0.08, high: 0.6, log: true}          # [Nm], the actuated joint
  mppi.Q[0]: {low: 2.0, high: 50.0, log: true}            # q1 error
  mppi.Q[1]: {low: 0.2, high: 5.0, log: true}             # q1 + q2 error
  mppi.Q[2]: {low: 0.02, high: 0.5, log: true}            # dq1
  mppi.Q[3]: {low: 0.02, high: 0.5, log: true}            # dq2
  mppi.R: {low: 0.02, high: 0.5, log: true}               # a scalar fills both joints
  mppi.P[0]: {low: 1.0, high: 25.0, log: true}            # terminal q1
  mppi.P[1]: {low: 1.0, high: 25.0, log: true}            # terminal q1 + q2
  mppi.terminal_coeff: {low: 1.0e4, high: 1.0e7, log: true}
  mppi.horizon: {low: 12, high: 32, step: 4}
  mppi.mppi_dt: {choices: [0.01, 0.015, 0.02, 0.025, 0.03]}
  mppi.smoothing_window: {low: 1, high: 5}
  detector.threshold: {low: 0.005, high: 0.15, log: true}   # call_gap [s]; resets leave 0.2 s
  stabilizer.name: {choices: [none, lqr]}
  stabilizer.enter: {low: 0.25, high: 1.5, log: true, when: {stabilizer.name: lqr}}
  estimator.velocity_filter: {choices: [none, observer]}
