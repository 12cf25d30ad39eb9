"""Warm-start generators by name: the core's two, and ``ar_eapo`` found through its entry point."""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from vimppi_controller import integrators, plugins, registry, warm_start
from vimppi_controller.config import ConfigError, load_config
from vimppi_controller.errors import input_error_types
from vimppi_controller.model import make_params


def _step():
    return integrators.get_integrator("variational")


def test_zero_and_keep() -> None:
    model = make_params("pendubot")
    U = jnp.arange(20.0).reshape(10, 2)
    x = jnp.zeros(4)
    assert warm_start.load_warm_params("zero", "pendubot", None, None, jnp.float64) == ()
    zero = warm_start.make_generator("zero", _step(), 0.02)
    keep = warm_start.make_generator("keep", _step(), 0.02)
    np.testing.assert_array_equal(zero((), model, x, U), np.zeros((10, 2)))
    np.testing.assert_array_equal(keep((), model, x, U), U)


def test_unknown_name_lists_the_valid_ones() -> None:
    with pytest.raises(ValueError, match=r"unknown warm start 'lqr': choose one of ar_eapo, keep"):
        warm_start.make_generator("lqr", _step(), 0.02)
    with pytest.raises(ConfigError, match=r"choose one of ar_eapo, keep, zero.*pip install -e"):
        load_config("pendubot", overrides=["warm_start.name=lqr"])


def test_a_name_cannot_be_taken_twice() -> None:
    warm_start.register_warm_start(warm_start.get_warm_start("zero"))  # the same: no change
    with pytest.raises(ValueError, match="registered twice"):
        warm_start.register_warm_start(warm_start.WarmStart("zero", warm_start.keep_start))
    assert warm_start.get_warm_start("zero").make is warm_start.zero_start


def test_policy_package_extensions_are_entry_points() -> None:
    """What ar_eapo_policy adds is declared in the package metadata and loads by name."""
    from ar_eapo_policy import warm_start as ar_eapo_warm_start
    from ar_eapo_policy.controller import make_ar_eapo_controller
    from ar_eapo_policy.loader import PolicyFileError

    points = plugins.entry_points(plugins.WARM_STARTS_GROUP)
    assert points["ar_eapo"].load() is ar_eapo_warm_start.AR_EAPO
    assert warm_start.get_warm_start("ar_eapo") is ar_eapo_warm_start.AR_EAPO
    assert "ar_eapo" in warm_start.warm_start_names()
    assert registry.CONTROLLERS["ar-eapo"] == "ar_eapo_policy.controller:make_ar_eapo_controller"
    module, name = registry.CONTROLLERS["ar-eapo"].split(":")
    assert getattr(__import__(module, fromlist=[name]), name) is make_ar_eapo_controller
    assert PolicyFileError in input_error_types()


def test_ar_eapo_rolls_the_project_policy_through_the_rollout_model() -> None:
    """The generator found by name: the actor's torque at each state of its own rollout."""
    from ar_eapo_policy.policy import jax_actor_action

    params = warm_start.load_warm_params("ar_eapo", "pendubot", None, None, jnp.float64)
    step, model = _step(), make_params("pendubot")
    generate = jax.jit(warm_start.make_generator("ar_eapo", step, 0.02))
    x = jnp.asarray([0.3, -0.2, 1.0, 0.5])
    U = np.asarray(generate(params, model, x, jnp.zeros((6, 2))))
    assert U.shape == (6, 2) and np.all(U[:, 1] == 0.0) and np.any(U[:, 0] != 0.0)
    xc = x
    for k in range(6):
        u = jnp.clip(jax_actor_action(params, xc), -model.torque_limit, model.torque_limit)
        u = u * model.actuation
        np.testing.assert_allclose(U[k], np.asarray(u), atol=1e-9)
        xc = step(model, xc, u, 0.02)
    assert np.all(np.abs(U[:, 0]) <= float(model.torque_limit[0]))
