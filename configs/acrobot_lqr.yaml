# VIMPPI for the acrobot with an LQR stabiliser at the top (issue 12, results/levers/lqr.md):
# Table I's MPPI swings up; inside e^T S e < enter the LQR on the model linearised at the
# upright holds the pendulum, until e^T S e > leave hands it back to MPPI.
extends: acrobot.yaml
stabilizer:
  name: lqr
