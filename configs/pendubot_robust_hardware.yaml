# Robust VIMPPI for the pendubot against the identified hardware model (issue 12):
# configs/pendubot_robust.yaml
# with the identified hardware model in the rollouts, the LQR and the estimator
# (design C.1, model 1.0 as identified: damping, Coulomb friction, motor inertia; SPEC
# section 9), and the hardware entries' 200 Hz loop. Friction-aware rollouts are what let
# MPPI swing up and the LQR hold against the friction of the real joints. Horizon 30 steps
# (0.6 s): with the 0.02 s delay and the motor lag the 0.4 s plans recovered slowly (0.74 s
# to the first upright sample after a reset); a 4-seed probe gained 3.2 s of uptime (about
# 2.4 ms per call at 1024 samples, inside the 5 ms period).
# Tuned and measured in the hardware-model stress protocol (results/leaderboard_hardware_model/),
# whose plant keeps the competition's 6 N m torque limit, so this config keeps it too. On
# the real system, whose entries (configs/pendubot_hardware.yaml) command at most
# [5.0, 0.5] N m, add `torque_limit: [5.0, 0.5]`; not measured with that limit.
extends: pendubot_robust.yaml
controller_dt: 0.005
mppi:
  horizon: 30
model:
  Ir: 6.287203962819607e-05
  b1: 0.001
  b2: 0.001
  cf1: 0.16
  cf2: 0.12
