# VIMPPI for the real acrobot, tuned on its calibrated twin (issue 31; measurements and
# the ablation: results/leaderboard_twin/README.md, "VIMPPI on the twin"):
# configs/acrobot_robust_hardware.yaml (Table I's MPPI, the LQR at the top, the model
# observer, model_1.0 identified online, 5 ms) with
# - soft bounds that keep the plans clear of the ICRA 2025 loop's limit resets (|dq| > 20
#   rad/s or |q| > 3.5 pi: a 1 s reset and a new swing-up each, most of the time VIMPPI
#   lost on the twin);
# - a 6 ms loop: on the twin the pendubot kept 43.3 s at 6 ms against 39.6 s at 5.34 ms,
#   39.1 s at 8 ms and 32.2 s at 10 ms (seeds 5-9, a fixed 1 ms latency), about 30 s at
#   5 ms; the acrobot 31.2 s at 6 ms, 30.5 s at 8 ms, about 29 s at 5 ms (the ablation);
# - 1024 samples: the largest K whose call p99 stays below a 5 ms period on a loaded
#   2-core machine (SCHED_FIFO, one XLA thread: results/benchmark_deadline.md; with the
#   passive joint driven, results/benchmark_deadline_twin.md: p99 4.8-5.6 ms at 6 ms,
#   with a reset every 100 calls);
# - the measured velocities as they come (no observer, no delay estimate): with the
#   latency charged as measured, at 6 ms, the observer's delay estimate ran to its
#   50 ms bound and the runs collapsed (pendubot seed 1: 1.2 s kept, 44.1 s without the
#   observer; 44.8 s with the observer at a fixed 1 ms latency).
# - the passive joint driven within the 0.5 N m the rules allow it (`passive_torque`;
#   the official hardware AR-EAPO policy also drives it with a 2-D action):
#   the acrobot kept 47.4 s against 31.2 s without it (seeds 5-9, fixed 1 ms latency):
#   sampled by MPPI (sigma 0.5) and driven by the LQR (its weight 3); with the LQR alone
#   on it, 35.9 s. The shoulder's Coulomb friction had held link 1 while the top drifted
#   away; 0.5 N m there overcomes it and steers link 1 directly.
extends: acrobot_robust_hardware.yaml
controller_dt: 0.006
passive_torque: 0.5         # [N m] on the passive joint: the rules' allowance
mppi:
  samples: 1024
  sigma: [0.5, 0.8]           # [N m]; the passive entry: MPPI's noise on the passive joint
  velocity_bound: 17.0          # [rad/s], 3 below the loop's reset
  velocity_bound_weight: 1.0e5  # stiff: a plan past it costs as much as missing the top
  angle_bound: 3.64             # [rad], pi + 0.5: the upright that winds no joint
  angle_bound_weight: 10.0      # light: a preference, not a wall (a wall traps a wound joint)
stabilizer:
  lqr_R_passive: 3.0        # the LQR's weight on the passive torque
estimator:
  velocity_filter: none
  position_gain: 0.0
  delay_estimate: false
