# The safety guard of the hardware entries (con_vimppi_<robot>.py read this file at import;
# copy it beside them). Keys: vimppi_controller/safety.py, SafetySettings. An unknown key or
# a bad value stops the import with a message. The torque limits (the rules' 6 N m active /
# 0.5 N m passive) and the period (the entry's dt) are set in the entry, not here.
safety:
  # answer to a failed plan or an overrun stop: zero | damping (-damping * dq, clipped);
  # a non-finite or stale state is always answered with zero torque
  safe_torque: zero
  damping: [0.0, 0.0]   # kd [N m s/rad] per joint, for safe_torque: damping
  # the motor replies are stale when the same state comes back for more than stale_calls
  # calls in a row or for more than stale_time seconds (0.2 s = 40 calls at 5 ms). On the
  # noiseless twin a pendubot held still by friction repeated its state for up to 19 calls
  stale_calls: 40
  stale_time: 0.2
  stale_tolerance: 0.0  # [rad, rad/s]; 0: only an exact repetition is "the same state"
  # from this many calls slower than the period in a row on, the safe torque
  overrun_calls: 3
