total_timesteps: 70000000
seed: 0
checkpoint_every: 1000000
trainer: jax
env:
  robot: acrobot
  dt: 0.01
  max_torque: 6.0
  max_velocity: 30.0
  max_steps: 1000
  Q:
  - 50.0
  - 50.0
  - 4.0
  - 2.0
  R: 1.0
  reward_scale: 0.001
  random_truncation_probability: 0.0
  reset_noise: 0.01
  n_envs: 64
  norm_obs: true
  vectorized: true
  scheme: simulation_v3
  n_disturbances: 15
  run_seconds: 60.0
  reset_length: 0.2
  passive_torque: 0.5
  randomisation_scale: 1.0
  twin: null
  limit_reset: truncate
algorithm:
  learning_rate: 0.0005
  n_steps: 128
  batch_size: 1024
  n_epochs: 4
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
  pi:
  - 256
  - 256
  vf:
  - 256
  - 256
  activation: relu
  log_std_init: 0.5
