# Robust VIMPPI for the pendubot (issue 12; measurements: results/robustness_v2/README.md):
# Table I's MPPI swings up; an LQR on the model linearised at the upright holds the top
# (configs/pendubot_lqr.yaml), MPPI is not called while it holds; the estimator filters
# the measured velocities with the model observer, which reads the velocity off the
# measured positions, and compensates a measurement delay that it estimates online; the
# model is identified online from the motion (rollouts, LQR and observer plan on it).
extends: pendubot_lqr.yaml
stabilizer:
  while_active: skip   # MPPI idles while the LQR holds (about 200x cheaper calls there)
estimator:
  velocity_filter: observer
  position_gain: 1.0   # the predicted velocity corrected by the encoders' position innovation / h
  velocity_gain: 0.05  # then the measured velocity blended in: about 0.05 of its noise is left
  delay_estimate: true
  delay_max: 0.05      # candidate delays 0, 0.002, ..., 0.05 s
identification:
  enabled: true        # inertias, mass distribution, motor inertia, damping, Coulomb friction
