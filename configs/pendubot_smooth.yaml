# VIMPPI for the pendubot: Table I with a smoothed update and a softer temperature, the same
# two changes as configs/acrobot_smooth.yaml (smoothing over 4 steps, lambda 5000) and the
# spin guard as a safety net (it never engaged in the runs below). On the pendubot they change
# nothing measurable: the paper protocol at 4096 x 20, seeds 0-19 (results/leaderboard_paper/,
# row vimppi-smooth): 49.07 +- 1.01 s against Table I's 48.82 +- 1.47 s, paired +0.25 +- 0.27 s
# per seed. It is here so that one --config 'configs/{robot}_smooth.yaml' serves both robots.
extends: pendubot.yaml
mppi:
  lambda: 5000.0
  smoothing_window: 4
spin_guard:
  energy: 8.0
