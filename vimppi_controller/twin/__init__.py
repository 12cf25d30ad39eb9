"""The real robot's twin: a calibrated model of the hardware stage, and its protocols.

* ``twin.model``: what the twin is (plant, actuation, sensing, timing, uncertainty) as a
  frozen, validated description loaded from ``configs/twin/<robot>.yaml``;
* ``twin.loop``: the hardware control loop of the competitions in simulation (period,
  latency, the previous reply's state, clipping, safety stop);
* ``twin.protocols``: the ICRA 2025 and IROS 2024 hardware-stage protocols on that loop;
* ``twin.records`` and ``twin.calibration``: the organisers' real-robot records, and the
  fit of a twin to them (``scripts/calibrate_twin.py``); ``twin.calibration_report``: the
  fit's report (``results/twin/<robot>/``).
"""
