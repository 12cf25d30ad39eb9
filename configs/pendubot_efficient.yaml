# Efficient VIMPPI for the pendubot: Table I tuned for the performance leaderboard's RealAI
# score (simulation_v2: swing-up time, energy, torque cost, torque smoothness, velocity cost)
# by scripts/tune.py, objective performance_v2, study results/tuning/pendubot_performance/
# (trial 3; held-out seeds 0-19: 0.618 against Table I's 0.187, every seed better).
# A gentle swing-up (torque weight 5.8, sigma 0.042, a 0.8 s look-ahead, smoothing over 4
# steps) and the LQR holding the top; 1024 samples, as tuned. Values as the study found them.
extends: pendubot.yaml
mppi:
  samples: 1024
  horizon: 32
  mppi_dt: 0.025
  lambda: 21.61963407140023
  sigma: [0.04175635913237735, 0.04175635913237735]
  Q: [16.54014786230386, 0.3120336791736228, 0.049453236439552836, 0.10926481555899104]
  R: [5.807773693017586, 5.807773693017586]
  P: [1.3669157837369248, 14.838729269297124, 2.0, 2.0]
  terminal_coeff: 2423.224390060892
  smoothing_window: 4
stabilizer:
  name: lqr
  enter: 0.3100781134424885
  while_active: skip   # MPPI idles while the LQR holds
