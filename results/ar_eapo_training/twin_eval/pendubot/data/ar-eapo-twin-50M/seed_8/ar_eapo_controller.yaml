# vmax 25 rad/s: max_velocity of /work/runs-train/twin/pendubot/config.yaml
controller: ar-eapo-hardware
policy: /work/runs-train/twin/pendubot/model.zip
vec_normalize: /work/runs-train/twin/pendubot/vec_normalize_env.pkl
robot: pendubot
vmax: 25.0
torque_limit: 6.0
passive_torque_limit: 0.5
dtype: float32
trust_pickles: false
filter: none
controller_dt: 0.01
known_policy: null
