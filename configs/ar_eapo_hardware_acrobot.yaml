# The ICRA 2025 hardware AR-EAPO entry for the acrobot, as deployed (upstream
# experiments/icra_2025/con_ar_eapo_acrobot.py, NumbaJITController), for
#   scripts/simulate.py --robot acrobot --controller ar-eapo-hardware \
#       --config configs/ar_eapo_hardware_acrobot.yaml
# These are the defaults ar-eapo-hardware (and ar-eapo) take for the official hardware
# policy, which is recognised by its SHA-256; the policy is the default one,
# ../shared/models/ar_eapo_hardware/acrobot beside the checkout (--policy for another copy).
controller: ar-eapo-hardware
robot: acrobot
vmax: 20.0                       # velocity scale [rad/s]: velocities clipped to it, then divided
torque_limit: 6.0                # actuated joint (joint 2) [N m], upstream max_torque
passive_torque_limit: 0.5        # passive joint [N m], upstream torque_compensation
dtype: float32                   # the NumbaJITController's float32 network
filter: lowpass                  # upstream lowpass_filter, applied in get_control_output
filter_alpha: [1.0, 1.0, 0.2, 0.2]
filter_x0: [0.0, 0.0, 0.0, 0.0]
filter_velocity_cut: 0.1         # [rad/s]: smaller velocities read as 0
controller_dt: 0.002             # the entry's period [s] (500 Hz)
