# Tuned by scripts/tune.py, study 'tune-pendubot-vimppi_pendubot', trial 2: simulation_v3 48.84 on tuning seeds 100,101.
# Evaluated with the overrides samples=1024 on top (pass them as --set).
# NOT SHIPPED: does not beat its base on held-out seeds 0-9 (see summary.md).
extends: pendubot.yaml
mppi:
  horizon: 12
  mppi_dt: 0.03
  ess_target: 18.29030930381357
  sigma: [0.5861079961711204, 0.5861079961711204]
  Q: [2.777681966646959, 0.3917663856321237, 0.03361483814665722, 0.16369531645246002]
  R: [0.04519771306320705, 0.04519771306320705]
  P: [4.48615718108965, 2.196303300458235, 2.0, 2.0]
  terminal_coeff: 29985.324349454386
detector: {threshold: 0.08644029442875435}
stabilizer: {name: lqr, enter: 0.5789239641162958}
