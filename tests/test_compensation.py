"""Friction compensation (``vimppi_controller/compensation.py``, section ``compensation``)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vimppi_controller.compensation import FrictionCompensation
from vimppi_controller.config import CompensationConfig, ConfigError, VIMPPIConfig, load_config


def test_torque_cancels_the_friction_model_and_is_limited():
    comp = FrictionCompensation(cf=(0.16, 0.12), b=(0.001, 0.02), smoothing=0.05, limit=(6, 0.5))
    c1, c2 = comp.torque(2.0, -1.0)
    assert c1 == pytest.approx(0.16 * math.tanh(40.0) + 0.002)
    assert c2 == pytest.approx(-0.12 * math.tanh(20.0) - 0.02)
    assert comp.torque(0.0, 0.0) == (0.0, 0.0)  # nothing at standstill
    # fades out below the smoothing velocity, odd in the velocity
    assert abs(comp.torque(0.01, 0.01)[1]) < 0.12 * 0.25
    assert comp.torque(-0.3, -0.3) == tuple(-v for v in comp.torque(0.3, 0.3))
    big = FrictionCompensation(cf=(0, 2.0), b=(0, 0), smoothing=0.05, limit=(6, 0.5))
    assert big.torque(0.0, 5.0)[1] == 0.5
    assert big.apply((4.0, 0.3), (0, 0, 0, 5.0), (5.0, 0.5)) == (4.0, 0.5)


def test_config_section_validates_and_stays_out_of_the_fingerprint_at_default():
    assert not CompensationConfig().enabled
    assert "compensation" not in VIMPPIConfig().to_dict()
    with pytest.raises(ConfigError, match=r"compensation\.cf must be two non-negative"):
        CompensationConfig(cf=(-0.1, 0.0))
    with pytest.raises(ConfigError, match="model_friction"):
        CompensationConfig(cf=(0.1, 0.1), model_friction="drop")
    with pytest.raises(ConfigError, match="unknown key"):
        load_config("pendubot_hardware", overrides=["compensation.sign=1"])


def test_controller_adds_the_compensation_on_the_passive_joint():
    from vimppi_controller.controller import VIMPPIController

    base = load_config("pendubot_hardware", overrides=["samples=64"])
    comp = load_config("pendubot_hardware", overrides=["samples=64", "compensation.cf=[0.0,0.12]"])
    x = np.array([0.2, 0.1, 0.5, 3.0])
    outs = []
    for cfg in (base, comp):
        c = VIMPPIController(cfg)
        c.init()
        outs.append(c.get_control_output_(x, 0.0))
    assert outs[0][1] == 0.0  # the plan keeps the passive joint at 0
    assert outs[1][1] == pytest.approx(0.12 * math.tanh(3.0 / 0.05))
    assert outs[1][0] == pytest.approx(outs[0][0])  # same seed, same plan on the active joint
    # model_friction remove: the plan's model loses the compensated friction
    cfg = load_config(
        "pendubot_robust_hardware",
        overrides=["samples=64", "compensation.cf=[0.0,0.1]", "compensation.model_friction=remove"],
    )
    c = VIMPPIController(cfg)
    assert float(c.model_params.cf2) == pytest.approx(0.12 - 0.1)
    assert float(c.model_params.cf1) == pytest.approx(0.16)
