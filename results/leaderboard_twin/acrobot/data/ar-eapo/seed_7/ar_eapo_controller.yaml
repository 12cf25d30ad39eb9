# vmax 30 rad/s: the official V3_AR_EAPO policy for the acrobot (data/policies/design_C.1/model_1.1/acrobot/V3_AR_EAPO), which upstream runs at vmax 30 rad/s
controller: ar-eapo
policy: /work/shared/models/ar_eapo/acrobot/model.zip
vec_normalize: /work/shared/models/ar_eapo/acrobot/vec_normalize_env.pkl
robot: acrobot
vmax: 30.0
torque_limit: 6.0
dtype: float32
trust_pickles: false
known_policy: V3_AR_EAPO (acrobot)
