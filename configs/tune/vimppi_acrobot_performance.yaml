# Search space for VIMPPI on the acrobot, objective performance_v2 (the RealAIGym performance
# leaderboard, simulation_v2: a 10 s swing-up scored by time, energy, torque cost, torque
# smoothness and velocity cost; scripts/tune.py, format: vimppi_controller/tuning/space.py).
# Table I plans the fastest swing-up with no regard for torque (configs/acrobot.yaml); this space
# adds what the RealAI score v2 prices: the torque weight R, the noise sigma, the velocity
# weights, smoothing, a longer or coarser look-ahead, and the LQR that holds the top calmly.
# The fixed overrides are the evaluation protocol (the leaderboard's 1024 samples) and MPPI
# idling while the LQR holds (no effect without it).
description: the knobs the performance leaderboard's RealAI score v2 prices, around Table I
robot: acrobot
base: acrobot
fixed: [samples=1024, stabilizer.while_active=skip]
params:
  temperature: {choices: [fixed, adaptive], virtual: true}
  mppi.lambda: {low: 5.0, high: 5.0e4, log: true, when: {temperature: fixed}}
  mppi.ess_target: {low: 4.0, high: 128.0, log: true, when: {temperature: adaptive}}
  mppi.sigma: {low: 0.03, high: 0.6, log: true}          # [Nm], the actuated joint
  mppi.Q[0]: {low: 2.0, high: 50.0, log: true}            # q1 error
  mppi.Q[1]: {low: 0.2, high: 5.0, log: true}             # q1 + q2 error
  mppi.Q[2]: {low: 0.02, high: 2.0, log: true}            # dq1 (the velocity cost)
  mppi.Q[3]: {low: 0.02, high: 2.0, log: true}            # dq2
  mppi.R: {low: 0.02, high: 20.0, log: true}              # torque (the torque cost and energy)
  mppi.P[0]: {low: 1.0, high: 25.0, log: true}            # terminal q1
  mppi.P[1]: {low: 1.0, high: 25.0, log: true}            # terminal q1 + q2
  mppi.terminal_coeff: {low: 1.0e3, high: 1.0e7, log: true}
  mppi.horizon: {low: 16, high: 32, step: 4}
  mppi.mppi_dt: {choices: [0.02, 0.025, 0.03]}
  mppi.smoothing_window: {low: 1, high: 5}                # the torque smoothness
  stabilizer.name: {choices: [none, lqr]}
  stabilizer.enter: {low: 0.25, high: 1.5, log: true, when: {stabilizer.name: lqr}}
