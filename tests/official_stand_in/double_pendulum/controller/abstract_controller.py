"""Stand-in for the official ``AbstractController`` (current upstream behaviour).

What it reproduces, because that is what a subclass of the official class meets:

* ``__init__`` runs the three setters (``set_filter_args``,
  ``set_friction_compensation``, ``set_gravity_compensation``), which assign
  ``filt, filt_x0, filt_dt, filt_plant, filt_simulator, filt_velocity_cut,
  filt_kwargs``, ``friction_terms`` and ``grav_plant``; then the logs
  ``x_hist, x_filt_hist, u_hist = [[0, 0]], u_fric_hist, u_grav_hist`` and
  ``disturbance_intervals = []``. A subclass that has a read-only property or a
  method under one of these names breaks there.
* ``init()`` builds the filter (``self.filter``), clears the logs (and assigns
  ``xfilt_hist``, as upstream does), then calls ``init_()``; the filter exists
  only after ``init()``, so ``get_control_output`` before ``init()`` fails, as in
  the upstream version we could read (an older one built the filter in
  ``__init__``): the stricter reading, so code that passes here runs on both.
* ``reset()`` re-runs the three setters, then calls ``reset_()``.
* ``set_goal`` assigns ``goal``, ``set_start`` assigns ``x0``.
* ``get_control_output(x, t)`` logs ``x``, filters it with the last torque
  ``u_hist[-1]``, calls ``get_control_output_(y, t)``, adds the friction and
  gravity torques *in place* to ``np.asarray`` of the result (so a read-only or
  integer array returned by ``get_control_output_`` fails, as upstream), logs
  and returns it.
* ``save(dir)`` calls ``save_(dir)``, then writes
  ``controller_abstract_parameters.yml`` into ``dir`` (which must exist).

Only the identity and ``lowpass`` filters are implemented; the Kalman filters
of upstream raise ``NotImplementedError`` here.
"""

from __future__ import annotations

import math
import os
from abc import ABC, abstractmethod
from typing import Any

import numpy as np
import yaml


def friction_regressor(dq: Any) -> np.ndarray:
    """``(2, 4)`` matrix ``Y`` with ``Y @ [cf1, b1, cf2, b2]`` the friction torques [Nm]."""
    return np.array(
        [
            [math.atan(100.0 * dq[0]), dq[0], 0.0, 0.0],
            [0.0, 0.0, math.atan(100.0 * dq[1]), dq[1]],
        ]
    )


class IdentityFilter:
    """Returns the measurement unchanged."""

    def __call__(self, x: Any, u: Any) -> Any:
        return x


class LowpassFilter:
    """``y_k = alpha x_k + (1 - alpha) y_{k-1}`` per state component, from ``x0``."""

    def __init__(self, alpha: Any, x0: Any) -> None:
        self.alpha = np.asarray(alpha, dtype=float)
        self.y = np.asarray(x0, dtype=float).copy()

    def __call__(self, x: Any, u: Any) -> np.ndarray:
        self.y = self.alpha * np.asarray(x, dtype=float) + (1.0 - self.alpha) * self.y
        return self.y.copy()


class AbstractController(ABC):
    """The official controller interface, as the current upstream class behaves."""

    def __init__(self) -> None:
        self.set_filter_args()
        self.set_friction_compensation()
        self.set_gravity_compensation()
        self.x_hist: list[Any] = []
        self.x_filt_hist: list[Any] = []
        self.u_hist: list[Any] = [[0.0, 0.0]]
        self.u_fric_hist: list[Any] = []
        self.u_grav_hist: list[Any] = []
        self.disturbance_intervals: list[Any] = []

    @abstractmethod
    def get_control_output_(self, x: Any, t: float | None = None) -> Any:
        """Torques ``(2,)`` [Nm] for the state ``x`` ``(4,)`` at time ``t`` [s]."""

    def get_control_output(self, x: Any, t: float | None = None) -> np.ndarray:
        """Filter, controller, friction and gravity compensation, logs."""
        self.x_hist.append(x)
        y = self.filter_measurement(x, self.u_hist[-1])
        self.x_filt_hist.append(y)
        u = np.asarray(self.get_control_output_(y, t))
        u_fric = self.get_friction_torque(y)
        self.u_fric_hist.append(u_fric)
        u += u_fric
        u_grav = self.get_gravity_torque(y)
        self.u_grav_hist.append(u_grav)
        u += u_grav
        self.u_hist.append(u)
        return u

    def set_parameters(self) -> None:  # noqa: B027 - an optional hook, not abstract, as upstream
        """Optional hook."""

    def init_(self) -> None:  # noqa: B027 - an optional hook, not abstract, as upstream
        """Optional hook, called by ``init``."""

    def init(self) -> None:
        self.init_filter()
        self.x_hist = []
        self.u_hist = [[0.0, 0.0]]
        self.u_fric_hist = []
        self.u_grav_hist = []
        self.xfilt_hist: list[Any] = []
        self.init_()

    def reset_(self) -> None:  # noqa: B027 - an optional hook, not abstract, as upstream
        """Optional hook, called by ``reset``."""

    def reset(self) -> None:
        self.set_filter_args()
        self.set_friction_compensation()
        self.set_gravity_compensation()
        self.reset_()

    def save(self, save_dir: str) -> None:
        self.save_(save_dir)
        g = self.grav_plant.g if self.grav_plant is not None else 0.0
        values = {
            "filt": self.filt,
            "filt_x0": [float(v) for v in self.filt_x0],
            "filt_dt": self.filt_dt,
            "filt_velocity_cut": self.filt_velocity_cut,
            "filt_kwargs": self.filt_kwargs,
            "coulomb_fric1": float(self.friction_terms[0]),
            "coulomb_fric2": float(self.friction_terms[2]),
            "damping1": float(self.friction_terms[1]),
            "damping2": float(self.friction_terms[3]),
            "gravity_compensation_g": g,
        }
        with open(os.path.join(save_dir, "controller_abstract_parameters.yml"), "w") as f:
            yaml.dump(values, f)

    def save_(self, save_dir: str) -> None:  # noqa: B027 - an optional hook, not abstract, as upstream
        """Optional hook, called by ``save``."""

    def set_start(self, x: Any) -> None:
        self.x0 = x

    def set_goal(self, x: Any) -> None:
        self.goal = x

    def get_forecast(self) -> tuple[list, list, list]:
        return [], [], []

    def get_init_trajectory(self) -> tuple[list, list, list]:
        return [], [], []

    def set_filter_args(
        self,
        filt: str | None = None,
        x0: Any = (np.pi, 0.0, 0.0, 0.0),
        dt: float = 0.001,
        plant: Any = None,
        simulator: Any = None,
        velocity_cut: float = -1.0,
        filter_kwargs: dict[str, Any] | None = None,
    ) -> None:
        self.filt = filt
        self.filt_x0 = list(x0)
        self.filt_dt = dt
        self.filt_plant = plant
        self.filt_simulator = simulator
        self.filt_velocity_cut = velocity_cut
        self.filt_kwargs = {} if filter_kwargs is None else filter_kwargs

    def init_filter(self) -> None:
        if self.filt == "lowpass":
            self.filter = LowpassFilter(self.filt_kwargs["lowpass_alpha"], self.filt_x0)
        elif self.filt in ("butter", "kalman", "unscented_kalman"):
            raise NotImplementedError(f"the stand-in package has no {self.filt!r} filter")
        else:
            self.filter = IdentityFilter()

    def filter_measurement(self, x: Any, last_u: Any) -> Any:
        x_filt = np.copy(x)
        if self.filt_velocity_cut > 0.0:
            for i in (2, 3):
                if abs(x_filt[i]) < self.filt_velocity_cut:
                    x_filt[i] = 0.0
        return self.filter(x_filt, last_u)

    def set_friction_compensation(
        self, damping: Any = (0.0, 0.0), coulomb_fric: Any = (0.0, 0.0)
    ) -> None:
        self.friction_terms = np.array([coulomb_fric[0], damping[0], coulomb_fric[1], damping[1]])

    def get_friction_torque(self, x: Any) -> np.ndarray:
        return np.dot(friction_regressor([x[2], x[3]]), self.friction_terms)

    def set_gravity_compensation(self, plant: Any = None) -> None:
        self.grav_plant = plant

    def get_gravity_torque(self, x: Any) -> np.ndarray:
        if self.grav_plant is None:
            return np.asarray([0.0, 0.0])
        g = self.grav_plant.gravity_vector(x)
        return np.asarray(-np.dot(self.grav_plant.B, g))
