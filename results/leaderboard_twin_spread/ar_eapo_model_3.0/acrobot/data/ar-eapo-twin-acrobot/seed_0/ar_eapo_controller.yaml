# vmax 20 rad/s: max_velocity of results/ar_eapo_training/acrobot_twin/config.yaml
controller: ar-eapo-hardware
policy: /work/main/results/ar_eapo_training/acrobot_twin/model.zip
vec_normalize: /work/main/results/ar_eapo_training/acrobot_twin/vec_normalize_env.pkl
robot: acrobot
vmax: 20.0
torque_limit: 6.0
passive_torque_limit: 0.5
dtype: float32
trust_pickles: false
filter: none
controller_dt: 0.01
known_policy: null
