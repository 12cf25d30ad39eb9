# Tuned by scripts/tune.py, study 'tune-acrobot-vimppi_acrobot_performance', trial 4: performance_v2 0.4085 on tuning seeds 100-102.
# Evaluated with the overrides samples=1024 stabilizer.while_active=skip on top (pass them as --set).
# Beats its base on held-out seeds 0-19 (see summary.md).
extends: acrobot.yaml
mppi:
  horizon: 32
  mppi_dt: 0.025
  lambda: 21.61963407140023
  sigma: [0.04175635913237735, 0.04175635913237735]
  Q: [16.54014786230386, 0.3120336791736228, 0.049453236439552836, 0.10926481555899104]
  R: [5.807773693017586, 5.807773693017586]
  P: [1.3669157837369248, 14.838729269297124, 2.0, 2.0]
  terminal_coeff: 2423.224390060892
  smoothing_window: 4
stabilizer: {name: lqr, enter: 0.3100781134424885}
