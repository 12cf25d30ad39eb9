# VIMPPI for the real pendubot, tuned on its calibrated twin (issue 31; measurements and
# the ablation: results/leaderboard_twin/README.md, "VIMPPI on the twin"):
# configs/pendubot_robust_hardware.yaml (Table I's MPPI, the LQR at the top, the model
# observer, model_1.0 identified online, horizon 30, 5 ms) with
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
#   on seeds 5-14 (fixed 1 ms latency) the pendubot kept 46.3 s with MPPI's noise there
#   0.1 N m and the LQR weight 10, against 44.8 s with noise 0.2 and 43.3 s (seeds 5-9)
#   without driving it; with noise 0.2 its first swing-up from rest stalled in the folded
#   state (link 1 up, link 2 down) for 2-5 s in 4 of the 10 runs of its measured-latency row.
# - the AR-EAPO warm start from the project's policy trained in the twin
#   (ar_eapo_policy/models/pendubot_twin, 14 M steps of `env.scheme: twin_icra2025`):
#   rolled through the rollout model at the first call and after each of the loop's
#   resets, it seeds the plan with a swing-up that does not stall in the folded state.
#   Fixed 1 ms latency: 47.5 s against 45.4 s without it on seeds 0-9, 47.1 against
#   46.2 s on seeds 10-19; at 256 samples 47.0 against 45.9 s (seeds 0-9). The same
#   warm start from the acrobot's twin policy or the official hardware one cost the
#   acrobot about 3 s (more limit resets): acrobot_twin has none
#   (results/leaderboard_twin_ablation/README.md, "The AR-EAPO warm start").
extends: pendubot_robust_hardware.yaml
controller_dt: 0.006
passive_torque: 0.5         # [N m] on the passive joint: the rules' allowance
mppi:
  samples: 1024
  sigma: [0.2, 0.1]           # [N m]; the passive entry: MPPI's noise on the passive joint
  velocity_bound: 17.0          # [rad/s], 3 below the loop's reset
  velocity_bound_weight: 1.0e5  # stiff: a plan past it costs as much as missing the top
  angle_bound: 3.64             # [rad], pi + 0.5: the upright that winds no joint
  angle_bound_weight: 10.0      # light: a preference, not a wall (a wall traps a wound joint)
stabilizer:
  lqr_R_passive: 10.0        # the LQR's weight on the passive torque
estimator:
  velocity_filter: none
  position_gain: 0.0
  delay_estimate: false
warm_start:
  name: ar_eapo
  policy: pendubot_twin       # ar_eapo_policy/models/pendubot_twin (a shipped policy's name)
