# AR-EAPO training of the pendubot policy for the real robot (JAX trainer, scheme twin_icra2025).
# Data only: see ar_eapo_policy/jax_twin_env.py (the environment) and ar_eapo_policy/training.py.
# Hyperparameters: those of configs/ar_eapo_pendubot_v3.yaml (the official V3 policy's, SPEC
# section 6, critic [256, 256]); only the environment differs.
# Episodes: the ICRA 2025 hardware stage (SPEC section 10) on the pendubot's calibrated twin
# (configs/twin/pendubot.yaml): 60 s runs from rest, 10 resets of 1 s by the motors' PID (kp 2,
# kd 0.3, position term capped at 3 N m), limit resets at |q| > 3.5 pi or |dq| > 20 rad/s;
# each reset ends the episode as a truncation.
total_timesteps: 50000000
seed: 0
checkpoint_every: 1000000
trainer: jax
env:
  robot: pendubot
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
  max_velocity: 25.0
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
  n_disturbances: 10             # ICRA 2025: 10 resets of 1 s in a 60 s run
  run_seconds: 60.0
  reset_length: 1.0
  # each run draws the twin's friction, damping, motor inertia and torque lag from its
  # one-sigma spreads (the per-run fits' scatter on the IROS 2024 records)
  randomisation_scale: 1.0
  twin: null                     # configs/twin/pendubot.yaml
algorithm:
  learning_rate: 5.0e-4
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
