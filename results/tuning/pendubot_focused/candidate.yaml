# Tuned by scripts/tune.py, study 'tune-pendubot-vimppi_pendubot_focused', trial 24: simulation_v3 49.73 on tuning seeds 100-102.
# Evaluated with the overrides samples=1024 on top (pass them as --set).
# NOT SHIPPED: not yet re-scored on the held-out seeds.
extends: pendubot.yaml
mppi:
  horizon: 28
  mppi_dt: 0.015
  lambda: 15.099541224734574
  sigma: [0.35032199412632636, 0.35032199412632636]
  Q: [17.906996849391295, 1.6899959724634963, 0.18684233207624548, 0.18993537714533576]
  R: [0.020579171157927515, 0.020579171157927515]
  P: [4.340725771975141, 2.996370583859092, 2.0, 2.0]
  terminal_coeff: 1623663.6616069167
stabilizer: {name: lqr, enter: 0.8474767312312548}
