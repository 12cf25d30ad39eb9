"""A stand-in for the official ``double_pendulum`` package, for tests only.

The official RealAIGym package is not on PyPI, so CI cannot install it. This
folder holds just enough of it to test what changes when it is installed:
``double_pendulum.controller.abstract_controller.AbstractController``, written
to behave like the current upstream class (what its ``__init__``, ``init``,
``reset``, ``set_goal``, ``set_start`` and ``save`` assign and call, and the
``get_control_output`` flow: filter, ``get_control_output_``, friction and
gravity compensation added in place, logs). Put ``tests/official_stand_in`` first
on ``sys.path`` (``PYTHONPATH``) before ``vimppi_controller`` is imported:
``vimppi_controller.abstract_controller`` chooses its base class at import.
"""
