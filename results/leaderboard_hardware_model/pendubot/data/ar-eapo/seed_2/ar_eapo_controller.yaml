# vmax 20 rad/s: max_velocity of /work/main/ar_eapo_policy/models/pendubot/config.yaml
controller: ar-eapo
policy: /work/main/ar_eapo_policy/models/pendubot/model.zip
vec_normalize: /work/main/ar_eapo_policy/models/pendubot/vec_normalize_env.pkl
robot: pendubot
vmax: 20.0
torque_limit: 6.0
dtype: float32
trust_pickles: false
known_policy: null
