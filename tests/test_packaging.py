"""Packaging: the configs and scripts a wheel ships, the console scripts, config lookup.

The repository's ``configs/`` and ``scripts/`` are the only copies; ``setup.py`` ships
them as ``vimppi_controller/configs/`` (package data) and ``vimppi_controller/cli/``.
The fast tests check the declarations and the lookup; the slow one builds the wheel
(``.ci/check_wheel`` also installs it into a fresh environment and runs it).
"""

from __future__ import annotations

import ast
import configparser
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from vimppi_controller import config

ROOT = Path(__file__).resolve().parents[1]


def _setup_keywords() -> dict:
    """The literal keyword arguments of the ``setup(...)`` call in setup.py."""
    tree = ast.parse((ROOT / "setup.py").read_text())
    call = next(
        node
        for node in ast.walk(tree)
        if isinstance(node, ast.Call) and getattr(node.func, "id", None) == "setup"
    )
    out = {}
    for kw in call.keywords:
        try:
            out[kw.arg] = ast.literal_eval(kw.value)
        except ValueError:
            continue  # computed values (find_packages, long_description)
    return out


def _console_scripts() -> dict[str, str]:
    items = _setup_keywords()["entry_points"]["console_scripts"]
    return dict(tuple(part.strip() for part in item.split("=")) for item in items)


def test_configs_and_scripts_are_mapped_into_the_package():
    kw = _setup_keywords()
    assert kw["package_dir"] == {
        "vimppi_controller.cli": "scripts",
        "vimppi_controller.configs": "configs",
    }
    assert kw["package_data"]["vimppi_controller.configs"] == [
        "*.yaml",
        "tune/*.yaml",
        "twin/*.yaml",
    ]
    assert (ROOT / "scripts" / "__init__.py").is_file()  # the cli package in an editable install


def test_every_console_script_runs_a_scripts_main():
    scripts = _console_scripts()
    for command in ("vimppi-simulate", "vimppi-score", "vimppi-leaderboard"):
        assert command in scripts
    for command, target in scripts.items():
        module, func = target.split(":")
        assert module.startswith("vimppi_controller.cli.") and func == "main", target
        path = ROOT / "scripts" / f"{module.rsplit('.', 1)[1]}.py"
        tree = ast.parse(path.read_text())
        mains = [n for n in tree.body if isinstance(n, ast.FunctionDef) and n.name == "main"]
        assert mains and mains[0].args.args[0].arg == "argv", f"{command}: {path} main(argv)"
        assert mains[0].returns is not None and ast.unparse(mains[0].returns) == "int", command
        assert command == "vimppi-" + path.stem.replace("_", "-"), command


def test_config_dir_prefers_package_data(tmp_path, monkeypatch):
    packaged = tmp_path / "site-packages" / "vimppi_controller"
    (packaged / "configs").mkdir(parents=True)
    monkeypatch.setattr(config.resources, "files", lambda name: packaged)
    assert config._find_config_dir() == packaged / "configs"
    (packaged / "configs").rmdir()  # a checkout or an editable install: configs/ beside it
    assert config._find_config_dir() == ROOT / "configs"
    assert config.CONFIG_DIR == ROOT / "configs"  # this suite runs from the checkout


def test_names_resolve_from_the_config_dir_and_errors_list_them(tmp_path, monkeypatch):
    shipped = tmp_path / "shipped"
    shipped.mkdir()
    for name in ("pendubot.yaml", "pendubot_hardware.yaml"):
        shutil.copy(ROOT / "configs" / name, shipped / name)
    monkeypatch.setattr(config, "CONFIG_DIR", shipped)
    monkeypatch.chdir(tmp_path)  # no configs/ here
    assert config.load_config("pendubot_hardware").controller_dt == 0.005
    assert config.load_config(robot="pendubot").mppi.samples == 4096
    mine = tmp_path / "mine.yaml"  # extends a shipped file by its name
    mine.write_text("extends: pendubot_hardware.yaml\nmppi:\n  samples: 256\n")
    cfg = config.load_config(mine)
    assert cfg.mppi.samples == 256 and cfg.controller_dt == 0.005
    with pytest.raises(config.ConfigError, match=r"available: pendubot, pendubot_hardware"):
        config.load_config("acrobot_hardware")
    with pytest.raises(config.ConfigError, match="ships 'pendubot': pass that name"):
        config.load_config("configs/pendubot.yaml")
    with pytest.raises(config.ConfigError, match=r"acrobot's default config .* is missing"):
        config.load_config(robot="acrobot")  # never silently the built-in defaults


@pytest.mark.slow
def test_built_wheel_ships_the_configs_and_the_scripts(tmp_path):
    if shutil.which("git") is None or not (ROOT / ".git").exists():
        pytest.skip("needs a git checkout to copy the sources from")
    files = subprocess.run(
        ["git", "ls-files", "--cached", "--others", "--exclude-standard"],
        cwd=ROOT, capture_output=True, text=True, check=True,
    ).stdout.split("\n")  # fmt: skip
    src = tmp_path / "src"
    for name in filter(None, files):
        if (ROOT / name).is_file():
            (src / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(ROOT / name, src / name)
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(tmp_path), "."],
        cwd=src, check=True, capture_output=True, timeout=600,
    )  # fmt: skip
    (wheel,) = tmp_path.glob("vimppi-*.whl")
    with zipfile.ZipFile(wheel) as zf:
        names = set(zf.namelist())
        for path in sorted((ROOT / "configs").glob("*.yaml")):
            shipped = zf.read(f"vimppi_controller/configs/{path.name}")
            assert shipped == path.read_bytes(), path.name
        for path in sorted((ROOT / "scripts").glob("*.py")):
            assert f"vimppi_controller/cli/{path.name}" in names, path.name
        assert not any(n.startswith("scripts/") or n.startswith("configs/") for n in names)
        entry_points = next(n for n in names if n.endswith(".dist-info/entry_points.txt"))
        parser = configparser.ConfigParser()
        parser.read_string(zf.read(entry_points).decode())
    assert dict(parser["console_scripts"]) == _console_scripts()
