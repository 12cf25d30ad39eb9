# vmax 20 rad/s: set explicitly
controller: ar-eapo
policy: /work/shared/models/ar_eapo_iros2024/acrobot/model.zip
vec_normalize: /work/shared/models/ar_eapo_iros2024/acrobot/vec_normalize_env.pkl
robot: acrobot
vmax: 20.0
torque_limit: 6.0
dtype: float32
trust_pickles: false
known_policy: AR_EAPO (acrobot)
