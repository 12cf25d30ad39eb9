# Tuned by scripts/tune.py, study 'tune-acrobot-vimppi_acrobot', trial 24: simulation_v3 46.73 on tuning seeds 100,101.
# Evaluated with the overrides samples=1024 on top (pass them as --set).
# Beats its base on held-out seeds 0-39 (see summary.md).
extends: acrobot.yaml
mppi:
  horizon: 28
  lambda: 7535.175124123605
  sigma: [0.18851577542704537, 0.18851577542704537]
  Q: [3.9948491371268005, 1.9236502086245975, 0.12339983377378246, 0.4799483394198825]
  R: [0.06993785530474927, 0.06993785530474927]
  P: [3.9200323140615687, 1.0333180408764675, 2.0, 2.0]
  terminal_coeff: 3022024.7870132923
  smoothing_window: 4
detector: {threshold: 0.04833421208126753}
