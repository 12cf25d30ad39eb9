# Robust VIMPPI for the acrobot against the identified hardware model (issue 12):
# configs/acrobot_robust.yaml
# with the identified hardware model in the rollouts, the LQR and the estimator
# (design C.1, model 1.0 as identified: damping, Coulomb friction, motor inertia; SPEC
# section 9), and the hardware entries' 200 Hz loop. Friction-aware rollouts are what let
# MPPI swing up and the LQR hold against the friction of the real joints. The acrobot's
# passive shoulder has the larger friction (0.16 N m): with sigma 0.2 MPPI stalled folded
# (q2 near pi) in an 8 s probe; sigma 0.5 explores enough to swing up in most runs, but 3 of
# the 10 hardware-model runs stalled folded from rest for the first 4 s (scripts/recoveries.py);
# sigma 0.8 swung up all five probed starts, those three included, within 2 s.
# Tuned and measured in the hardware-model stress protocol (results/leaderboard_hardware_model/),
# whose plant keeps the competition's 6 N m torque limit, so this config keeps it too. On
# the real system, whose entries (configs/acrobot_hardware.yaml) command at most
# [0.5, 5.0] N m, add `torque_limit: [0.5, 5.0]`; not measured with that limit.
extends: acrobot_robust.yaml
controller_dt: 0.005
mppi:
  sigma: [0.8, 0.8]
model:
  Ir: 6.287203962819607e-05
  b1: 0.001
  b2: 0.001
  cf1: 0.16
  cf2: 0.12
