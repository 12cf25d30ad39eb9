# vmax 25 rad/s: max_velocity of /work/wt-s3run/ar_eapo_policy/models/pendubot_twin/config.yaml
controller: ar-eapo-hardware
policy: /work/wt-s3run/ar_eapo_policy/models/pendubot_twin/model.zip
vec_normalize: /work/wt-s3run/ar_eapo_policy/models/pendubot_twin/vec_normalize_env.pkl
robot: pendubot
vmax: 25.0
torque_limit: 6.0
passive_torque_limit: 0.5
dtype: float32
trust_pickles: false
filter: none
controller_dt: 0.01
known_policy: null
