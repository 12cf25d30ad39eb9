# VIMPPI for the acrobot: Table I with a smoothed update and a softer temperature (issue 13).
# Two of Table I's knobs changed, the ones the top trials of the tuning study shared
# (results/tuning/acrobot/: smoothing over 4 steps in all six above 45 s, lambda in the
# thousands in the five with a fixed temperature), plus the spin
# guard as a safety net (it never engaged in the runs below). The paper protocol at 4096 x 20,
# seeds 0-19 (results/leaderboard_paper/, row vimppi-smooth): 45.28 +- 2.01 s against Table
# I's 43.49 +- 1.81 s, paired +1.79 +- 0.35 s per seed; after a reset the pendulum settles in
# 0.79 s (median) against Table I's 0.92 s and reaches the top as fast (0.59 s against 0.61 s).
extends: acrobot.yaml
mppi:
  lambda: 5000.0
  smoothing_window: 4
spin_guard:
  energy: 8.0
