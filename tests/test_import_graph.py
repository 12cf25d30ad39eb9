"""Dependencies point one way: no module of ``vimppi_controller`` imports ``ar_eapo_policy``.

The core finds what ``ar_eapo_policy`` adds (the ``ar-eapo`` controller, the ``ar_eapo``
warm start, the policy-file error) by name through entry points
(``vimppi_controller/plugins.py``), so the check is on the source itself: every
``import`` statement and every ``importlib.import_module``/``__import__`` call with a
literal name, in every file of the package, lead-in text aside.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CORE = ROOT / "vimppi_controller"
UPPER = "ar_eapo_policy"


def imported_modules(source: str, module: str) -> set[str]:
    """The modules a source file imports: statements (relative ones resolved against
    ``module``, the file's dotted name) and dynamic imports of literal names."""
    found: set[str] = set()
    package = module.rsplit(".", 1)[0]
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            origin = node.module or ""
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                origin = ".".join([*base, node.module] if node.module else base)
            found.add(origin)
            # a name imported from a package may be a submodule
            found.update(f"{origin}.{alias.name}" for alias in node.names)
        elif isinstance(node, ast.Call):
            func = node.func
            name = func.attr if isinstance(func, ast.Attribute) else getattr(func, "id", "")
            if name in ("import_module", "__import__") and node.args:
                arg = node.args[0]
                if isinstance(arg, ast.Constant) and isinstance(arg.value, str):
                    found.add(arg.value)
    return found


def _dotted(path: Path) -> str:
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def test_no_core_module_imports_the_policy_package() -> None:
    files = sorted(CORE.rglob("*.py"))
    assert len(files) > 40  # the whole package, subpackages included
    offenders = {
        _dotted(path): sorted(
            m
            for m in imported_modules(path.read_text(encoding="utf-8"), _dotted(path))
            if m == UPPER or m.startswith(UPPER + ".")
        )
        for path in files
    }
    offenders = {k: v for k, v in offenders.items() if v}
    assert not offenders, (
        f"vimppi_controller must not import {UPPER} (the core sits below it): {offenders}. "
        "Declare what the core needs from it as an entry point (vimppi_controller/plugins.py)"
    )


def test_the_checker_sees_every_form_of_import() -> None:
    source = (
        "import ar_eapo_policy.loader as l\n"
        "from ar_eapo_policy import policy\n"
        "from . import costs\n"
        "from ..model import make_params\n"
        "def f():\n"
        "    import importlib\n"
        "    importlib.import_module('ar_eapo_policy.controller')\n"
        "    __import__('numpy')\n"
    )
    assert imported_modules(source, "vimppi_controller.harness.stage") == {
        "ar_eapo_policy.loader", "ar_eapo_policy", "ar_eapo_policy.policy",
        "vimppi_controller.harness", "vimppi_controller.harness.costs",
        "vimppi_controller.model", "vimppi_controller.model.make_params", "importlib",
        "ar_eapo_policy.controller", "numpy",
    }  # fmt: skip
    # and the policy package does import the core (the direction that is allowed)
    warm = ROOT / UPPER / "warm_start.py"
    assert "vimppi_controller.warm_start" in imported_modules(warm.read_text(), _dotted(warm))


def test_importing_the_whole_core_and_an_ar_eapo_config_imports_no_policy_module() -> None:
    """At run time too: every module of the package, and a config naming the AR-EAPO warm
    start validated (found through its entry point, not loaded)."""
    code = (
        "import importlib, pkgutil, sys\n"
        "import vimppi_controller\n"
        "for m in pkgutil.walk_packages(vimppi_controller.__path__, 'vimppi_controller.'):\n"
        "    importlib.import_module(m.name)\n"
        "from vimppi_controller.config import load_config\n"
        "from vimppi_controller import registry\n"
        "assert load_config('pendubot_ar_eapo').warm_start.name == 'ar_eapo'\n"
        "assert 'ar-eapo' in registry.CONTROLLERS\n"
        f"print(sorted(m for m in sys.modules if m.split('.')[0] == {UPPER!r}))\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=120
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"
