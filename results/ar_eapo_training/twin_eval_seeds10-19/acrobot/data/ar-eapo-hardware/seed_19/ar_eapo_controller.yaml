# vmax 20 rad/s: the official ICRA 2025 hardware V3_AR_EAPO policy for the acrobot (data/policies/design_C.1/model_1.0/acrobot/V3_AR_EAPO; a 2-D action, one torque per joint), which the ICRA 2025 hardware entry runs at vmax 20 rad/s with 0.5 N m on the passive joint
controller: ar-eapo-hardware
policy: /work/shared/models/ar_eapo_hardware/acrobot/model.zip
vec_normalize: /work/shared/models/ar_eapo_hardware/acrobot/vec_normalize_env.pkl
robot: acrobot
vmax: 20.0
torque_limit: 6.0
passive_torque_limit: 0.5
dtype: float32
trust_pickles: false
filter: lowpass
filter_alpha:
- 1.0
- 1.0
- 0.2
- 0.2
filter_x0:
- 0.0
- 0.0
- 0.0
- 0.0
filter_velocity_cut: 0.1
controller_dt: 0.002
known_policy: V3_AR_EAPO ICRA 2025 hardware (acrobot)
