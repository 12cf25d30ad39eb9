"""Extensions found by name: how packages built on the core add to its registries.

``vimppi_controller`` is the core and imports nothing from the packages built on it
(``ar_eapo_policy`` among them; ``tests/test_import_graph.py`` checks it). A package
that adds a controller, a warm-start generator or an input-error type declares it as
an entry point of its distribution (``setup.py``'s ``entry_points``), and the core
finds it by name without importing the package until the name is used:

* ``vimppi.controllers``: ``name = module:factory``, a controller factory with the
  signature of ``registry.make_controller`` (``ar-eapo``);
* ``vimppi.warm_starts``: ``name = module:object``, a ``warm_start.WarmStart``
  registered under the same name (``ar_eapo``);
* ``vimppi.input_errors``: ``name = module:ExceptionClass``, an exception type that
  means bad input, reported in one line by the scripts (``errors.input_error_types``).

Entry points are read from the installed metadata, once per process. A checkout
installed in editable mode before an entry point was added lacks it: installing it
again (``python -m pip install -e .``) writes the metadata anew.
"""

from __future__ import annotations

import functools
import importlib.metadata

#: Controller factories by name (``registry.CONTROLLERS``).
CONTROLLERS_GROUP = "vimppi.controllers"
#: Warm-start generators by name (``warm_start.get_warm_start``).
WARM_STARTS_GROUP = "vimppi.warm_starts"
#: Exception types that mean bad input (``errors.input_error_types``).
INPUT_ERRORS_GROUP = "vimppi.input_errors"

#: Appended to "unknown name" messages: what to do when a plugin seems to be missing.
STALE_METADATA_HINT = (
    "names added by installed packages come from their entry points; after pulling a "
    "version that adds one, install the checkout again (python -m pip install -e .)"
)


@functools.cache
def entry_points(group: str) -> dict[str, importlib.metadata.EntryPoint]:
    """The entry points of ``group`` by name (the first one found wins), read once."""
    found: dict[str, importlib.metadata.EntryPoint] = {}
    for point in importlib.metadata.entry_points(group=group):
        found.setdefault(point.name, point)
    return found
