# Stage 2 of the acrobot's training for the real robot: a fine-tune of the
# configs/ar_eapo_acrobot_twin.yaml run from its 25 M-step checkpoint, to 35 M steps, with
# - env.limit_reset: continue: a limit reset (|q| > 3.5 pi or |dq| > 20 rad/s, a 1 s reset
#   and a new swing-up on the robot) is charged to the policy: the step's reward adds the
#   reset phase's state cost net of the average reward, and the value after it is the value
#   of the state the reset left. Stage 1 ended every episode as a timeout, limit resets too,
#   so spinning out cost its policies nothing: they kept 14-28 limit resets a run on the
#   twin where the official hardware policy has none;
# - learning_rate 2.0e-4 (from 5.0e-4): the same fine-tune at 5.0e-4 swung between
#   20 and 42 s from checkpoint to checkpoint on the twin, at 2.0e-4 it held 41-42 s.
# Measurements: results/ar_eapo_training/README.md, "The acrobot: limit resets".
#   python scripts/train_ar_eapo.py --config configs/ar_eapo_acrobot_twin_finetune.yaml \
#       --out runs/acrobot_twin_ft --total-steps 35000000 \
#       --resume runs/acrobot_twin/checkpoints/model_25001984_steps.zip
# The rest is stage 1's config (its comments below).
# AR-EAPO training of the acrobot policy for the real robot (JAX trainer, scheme twin_icra2025).
# Data only: see ar_eapo_policy/jax_twin_env.py (the environment) and ar_eapo_policy/training.py.
# Hyperparameters: those of configs/ar_eapo_acrobot_v3.yaml (the official V3 policy's, SPEC
# section 6, critic [256, 256]); only the environment differs.
# Episodes: the ICRA 2025 hardware stage (SPEC section 10) on the acrobot's calibrated twin
# (configs/twin/acrobot.yaml): 60 s runs from rest, 10 resets of 1 s by the motors' PID (kp 2,
# kd 0.3, position term capped at 3 N m), limit resets at |q| > 3.5 pi or |dq| > 20 rad/s;
# each reset ends the episode as a truncation.
total_timesteps: 35000000        # stage 2 ends at 35 M steps (stage 1 to 25 M, then this)
seed: 0
checkpoint_every: 1000000
trainer: jax
env:
  robot: acrobot
  # 10 ms, the upstream training's step (SPEC section 6), for which the v3 hyperparameters
  # (n_steps 128, gae_lambda 0.8) were tuned: the official policies, the hardware ones
  # included, were trained at it (and the hardware one then run at 2 ms). The replies the
  # policy sees are then one 10 ms period old, more than the robot's 2 ms loop gives. At
  # 2 ms a rollout of 128 steps would cover 0.26 s and 50 M steps a fifth of the time.
  # The loader runs the policy at this period unless `controller_dt` says otherwise.
  dt: 0.01
  max_torque: 6.0                # active joint [N m], the loop's and the rules' limit
  passive_torque: 0.5            # passive joint [N m] at action 1: the rules' 0.5 N m
  # velocity scale of the observation: the hardware entry's (25 pendubot / 20 acrobot); the
  # motors' velocity estimate saturates at 22.5 rad/s anyway
  max_velocity: 20.0
  # an episode is cut by the next reset (at most ~5.5 s = 2700 steps apart); max_steps only
  # guards against a run without resets
  max_steps: 100000
  Q: [50.0, 50.0, 4.0, 2.0]      # reward: the existing schemes' (SPEC section 6)
  R: 1.0
  reward_scale: 1.0e-3
  random_truncation_probability: 0.0   # the protocol alone ends episodes
  reset_noise: 0.01              # from rest (a 0.01 rad / rad/s spread, as v3)
  n_envs: 64
  norm_obs: true
  scheme: twin_icra2025
  limit_reset: continue   # stage 2: the policy pays for its limit resets (above)
  n_disturbances: 10             # ICRA 2025: 10 resets of 1 s in a 60 s run
  run_seconds: 60.0
  reset_length: 1.0
  # each run draws the twin's friction, damping, motor inertia and torque lag from its
  # one-sigma spreads (the per-run fits' scatter on the IROS 2024 records)
  randomisation_scale: 1.0
  twin: null                     # configs/twin/acrobot.yaml
algorithm:
  learning_rate: 2.0e-4          # stage 2 (above)
  n_steps: 128
  batch_size: 1024
  n_epochs: 6
  gae_lambda: 0.8
  clip_range: 0.05
  normalize_advantage: true
  vf_coef: 0.25
  max_grad_norm: 10.0
  tau: 1.0
  e_lambda: 0.8
  c2: 0.5
  r_step_size: 0.01
  use_trace: true
  use_advantage: true
policy:
  pi: [256, 256]
  vf: [256, 256]
  activation: relu
  log_std_init: 0.5
