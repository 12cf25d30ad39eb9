"""Bad input versus bugs: what a script reports in one line, and how.

A script reports a mistake in what the user gave it as one line,
``<script>: error: <message>``, and exits with status 2 (argparse's convention for
usage errors). Bad input is one of the project's own error types:

* ``vimppi_controller.config.ConfigError``: config keys and values, YAML syntax
  (the message names the file and line), config files that do not exist;
* the exception types packages declare as entry points of ``vimppi.input_errors``
  (``vimppi_controller.plugins``): ``ar_eapo_policy.loader.PolicyFileError``, for
  policy files and folders;
* ``vimppi_controller.harness.trajectory.TrajectoryError``: trajectory files;
* ``FileExistsError``: an existing result, kept unless ``--force``;
* ``FileNotFoundError``: a path given on the command line that does not exist;
* ``UsageError``: any other option value that cannot be used (the message names the
  option and what to give instead).

Anything else is a bug and keeps its traceback. Usage::

    with exit_on_input_error(parser.prog):
        ...  # build the controller, read the files, run
"""

from __future__ import annotations

import contextlib
import sys
from collections.abc import Iterator


class UsageError(ValueError):
    """An option's value that cannot be used; the message names the option and the fix."""


def input_error_types() -> tuple[type[Exception], ...]:
    """The exception types that mean bad input (imported on demand: no torch at import)."""
    from vimppi_controller import plugins
    from vimppi_controller.config import ConfigError
    from vimppi_controller.harness.trajectory import TrajectoryError

    declared = [p.load() for p in plugins.entry_points(plugins.INPUT_ERRORS_GROUP).values()]
    return (
        ConfigError,
        *declared,
        TrajectoryError,
        UsageError,
        FileExistsError,
        FileNotFoundError,
    )


def format_input_error(prog: str, err: BaseException) -> str:
    """``<prog>: error: <message>`` on one line (line breaks in the message become ``; ``)."""
    lines = [line.strip() for line in str(err).splitlines() if line.strip()]
    return f"{prog}: error: {'; '.join(lines) or type(err).__name__}"


@contextlib.contextmanager
def exit_on_input_error(prog: str) -> Iterator[None]:
    """Turn bad input raised inside the block into one line on stderr and ``SystemExit(2)``.

    Args:
        prog: the script's name as the user typed it (``parser.prog``).
    """
    try:
        yield
    except input_error_types() as err:
        print(format_input_error(prog, err), file=sys.stderr)
        raise SystemExit(2) from None
