# The fast variant of configs/ar_eapo_acrobot_v3.yaml: 2 epochs per update instead of 6, the
# rest the same. On this 2-core machine (quiet) the trainer then runs 46,600 env steps/s
# against 20,800 with 6 epochs (results/ar_eapo_training/benchmark.md), 50 M steps in 18 min.
# Per step it learns as fast as 6 epochs on the pendubot, much more slowly on the acrobot
# (19 s at 50 M steps against 38 s; results/ar_eapo_training/README.md, "The fast runs").
# AR-EAPO training of the acrobot policy on the simulation stage's episodes (JAX trainer).
# Data only: see ar_eapo_policy/training.py and ar_eapo_policy/jax_env.py.
# Hyperparameters: the official V3 policy's (shared/models/ar_eapo/acrobot/model.zip
# stores tau 1.0, e_lambda 0.8, log_std_init 0.5; the rest as the upstream config.yaml,
# SPEC section 6), velocity scale 30 rad/s as the simulation stage runs the V3 policies.
# Episodes: scheme simulation_v3 (60 s runs from rest with the protocol's 15 resets, each
# reset a truncation), instead of the upstream start near rest with random truncation.
# Critic [256, 256] instead of the official [512, 512]: measured on pendubot, the same reward
# and uptime per environment step over the first 1.5 M steps (6 epochs both; fewer epochs
# learn slower per step) at 2.5x the speed, the 512-wide critic being 80 % of the update's
# arithmetic (results/ar_eapo_training/README.md, "Choosing the settings").
total_timesteps: 100000000     # twice the official budget: 2 epochs learn it much more slowly per step
seed: 0
checkpoint_every: 1000000
trainer: jax
env:
  robot: acrobot
  dt: 0.01
  max_torque: 6.0
  max_velocity: 30.0
  max_steps: 1000
  Q: [50.0, 50.0, 4.0, 2.0]
  R: 1.0
  reward_scale: 1.0e-3
  random_truncation_probability: 0.0
  reset_noise: 0.01
  n_envs: 64
  norm_obs: true
  scheme: simulation_v3
  n_disturbances: 15
  run_seconds: 60.0
  reset_length: 0.2
algorithm:
  learning_rate: 5.0e-4
  n_steps: 128
  batch_size: 1024
  n_epochs: 2                    # the fast variant (above)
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
