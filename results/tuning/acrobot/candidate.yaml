# Tuned by scripts/tune.py, study 'tune-acrobot-vimppi_acrobot', trial 4: simulation_v3 43.39 on tuning seeds 100,101.
# Evaluated with the overrides samples=1024 on top (pass them as --set).
# NOT SHIPPED: does not beat its base on held-out seeds 0-9 (see summary.md).
extends: acrobot.yaml
mppi:
  horizon: 32
  mppi_dt: 0.015
  lambda: 162.15296911082618
  sigma: [0.0982996980308866, 0.0982996980308866]
  Q: [3.6262849785872096, 1.0218074038256284, 0.3118799035745477, 0.04774896304948263]
  R: [0.05562569503405993, 0.05562569503405993]
  P: [2.129554657798393, 11.449141370396, 2.0, 2.0]
  terminal_coeff: 743466.7845077174
  smoothing_window: 4
detector: {threshold: 0.009518375577176231}
