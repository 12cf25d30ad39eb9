"""The plant and loop of a simulation-stage episode: the official one and a hardware-model stress.

``StageProtocol`` is frozen data: the plant model, the integration step, how often
the controller is called, and the imperfections between plant and controller
(``harness.conditions``). ``SIMULATION_V3`` is the RealAIGym simulation stage
(competition model, RK4 at 0.002 s, the controller at every step, no noise, no
delay). ``hardware_model_protocol`` builds the stress run of issue 12:

* the plant is the identified hardware model (``HARDWARE_MODEL``: design C.1
  model 1.0 as identified, with damping b = 0.001, Coulomb friction
  cf = [0.16, 0.12] N m and motor inertia Ir = 6.29e-5 kg m^2), while every
  controller keeps its own configured model;
* RK4 at 0.001 s, the controller called every 5 steps (200 Hz, the period of
  the hardware entries), its command held in between;
* by default velocity-measurement noise of std 0.05 rad/s, a measurement delay
  of 0.02 s (whole state, 20 plant steps; the ICRA 2025 winner reports about
  0.025 s on the real system) and a motor response of 0.5 per 1 ms step (a
  first-order lag with a time constant of about 1.4 ms), each configurable.

The perturbation wrapper (15 random resets) is the same as in the simulation
stage; it runs inside the loop at the control rate and sees the measured state.
The noise of a run is seeded from its perturbation seed.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from vimppi_controller import model as m
from vimppi_controller.harness.conditions import Conditions
from vimppi_controller.harness.simulator import DT
from vimppi_controller.model import ModelParams

#: The identified real system (official ``design_C.1/model_1.0/model_parameters.yml``).
HARDWARE_MODEL: dict[str, float] = {
    "m1": 0.5234602302310271,
    "m2": 0.6255677234174437,
    "l1": 0.2,
    "l2": 0.3,
    "r1": 0.2,
    "r2": 0.25569305436052964,
    "I1": 0.031887199591513114,
    "I2": 0.05086984812807257,
    "Ir": 6.287203962819607e-05,
    "gr": 6.0,
    "b1": 0.001,
    "b2": 0.001,
    "cf1": 0.16,
    "cf2": 0.12,
    "g": 9.81,
}
#: Defaults of the hardware-model stress run.
HARDWARE_DEFAULTS: dict[str, float] = {
    "dt": 0.001,
    "control_dt": 0.005,
    "velocity_noise": 0.05,
    "delay": 0.02,
    "torque_response": 0.5,
}


@dataclass(frozen=True)
class StageProtocol:
    """How an episode is simulated (see the module docstring).

    Attributes:
        name: ``simulation_v3`` or ``hardware_model``.
        plant_model: plant parameters in the official key spelling (``None``:
            the competition model); the plant always has [6, 6] Nm limits.
        dt: integration step [s].
        control_every: the controller is called every this many steps.
        velocity_noise: std of the noise on the measured velocities [rad/s].
        delay: measurement delay of the whole state [s].
        torque_response: motor responsiveness per step (1: the command at once).
    """

    name: str = "simulation_v3"
    plant_model: Mapping[str, float] | None = field(default=None, hash=False)
    dt: float = DT
    control_every: int = 1
    velocity_noise: float = 0.0
    delay: float = 0.0
    torque_response: float = 1.0

    def __post_init__(self) -> None:
        if not self.dt > 0:
            raise ValueError(f"dt must be positive, got {self.dt}")
        if int(self.control_every) != self.control_every or self.control_every < 1:
            raise ValueError(f"control_every must be a positive integer, got {self.control_every}")
        if self.plant_model is not None:
            object.__setattr__(self, "plant_model", dict(self.plant_model))
        self.conditions(0)  # validates noise, delay and response

    @property
    def control_dt(self) -> float:
        """Control period [s]."""
        return self.control_every * self.dt

    @property
    def official(self) -> bool:
        """Whether this is the unmodified simulation stage."""
        return self == SIMULATION_V3

    def plant_params(self) -> ModelParams:
        """The plant: both motors, [6, 6] Nm (the wrapper's PID uses both)."""
        return m.plant_params(dict(self.plant_model) if self.plant_model else None)

    def conditions(self, seed: int | None) -> Conditions:
        """The imperfections of the run with perturbation seed ``seed``."""
        noisy = self.velocity_noise > 0.0
        noise_seed = None
        if noisy:
            seq = np.random.SeedSequence([0 if seed is None else int(seed), 0x5EED])
            noise_seed = int(seq.generate_state(1)[0])
        return Conditions(
            meas_noise_sigmas=(0.0, 0.0, self.velocity_noise, self.velocity_noise),
            delay=float(self.delay),
            delay_mode="posvel" if self.delay > 0 else "None",
            u_responsiveness=float(self.torque_response),
            noise_seed=noise_seed,
        )

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready description (for fingerprints and tables)."""
        return {
            "name": self.name,
            "plant_model": dict(self.plant_model) if self.plant_model else None,
            "dt": self.dt,
            "control_every": int(self.control_every),
            "velocity_noise": self.velocity_noise,
            "delay": self.delay,
            "torque_response": self.torque_response,
        }

    def describe(self) -> str:
        """One sentence for the tables."""
        if self.official:
            return "RealAIGym simulation stage v3: RK4 plant at dt 0.002 s"
        plant = (
            "the identified hardware model"
            if self.plant_model == HARDWARE_MODEL
            else ("a custom plant model" if self.plant_model else "the competition model")
        )
        return (
            f"hardware-model stress run: {plant} as the plant (RK4 at dt {self.dt:g} s), "
            f"the controller at {1.0 / self.control_dt:g} Hz with its command held, velocity "
            f"noise std {self.velocity_noise:g} rad/s, measurement delay {self.delay:g} s, "
            f"motor response {self.torque_response:g} per step; controllers keep their own model"
        )


SIMULATION_V3 = StageProtocol()


def hardware_model_protocol(
    *,
    velocity_noise: float = HARDWARE_DEFAULTS["velocity_noise"],
    delay: float = HARDWARE_DEFAULTS["delay"],
    torque_response: float = HARDWARE_DEFAULTS["torque_response"],
    control_dt: float = HARDWARE_DEFAULTS["control_dt"],
    dt: float = HARDWARE_DEFAULTS["dt"],
    plant_model: Mapping[str, float] | None = None,
) -> StageProtocol:
    """The hardware-model stress protocol (defaults: ``HARDWARE_DEFAULTS``)."""
    every = round(control_dt / dt)
    if every < 1 or abs(every * dt - control_dt) > 1e-12:
        raise ValueError(
            f"control_dt {control_dt} s must be a whole multiple of the plant step dt {dt} s"
        )
    return StageProtocol(
        name="hardware_model",
        plant_model=dict(plant_model) if plant_model is not None else dict(HARDWARE_MODEL),
        dt=float(dt),
        control_every=int(every),
        velocity_noise=float(velocity_noise),
        delay=float(delay),
        torque_response=float(torque_response),
    )
