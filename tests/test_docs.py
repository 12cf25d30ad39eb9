"""The front page and the manual say what the code and the committed results say.

* The README is short, and its stage table is what ``docs/tools/stages.py`` makes of the
  committed summaries: any difference fails.
* Every command in the README's and the manual's code blocks names a script, options and
  repository files that exist; every Python block compiles and its imports resolve; every
  YAML example that ``extends`` a config loads.
* The blocks marked ``<!-- docs-test: run -->`` run, with ``runs/`` pointed at a temporary
  folder (``needs ../shared``: skipped without the shared fixtures).
* The configuration reference describes every key of the VIMPPI config.

``mkdocs build --strict`` (``.ci/run``) checks the manual's links and references.
"""

from __future__ import annotations

import ast
import contextlib
import importlib
import io
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import ROOT, SHARED, load_script

README = ROOT / "README.md"
PAGES = sorted((ROOT / "docs").rglob("*.md"))
MARKDOWN = [README, *PAGES]
#: ``<!-- docs-test: run[, needs ../shared] -->`` right above a fenced block.
RUN_MARK = re.compile(r"<!-- docs-test: run(?P<shared>, needs \.\./shared)? -->")
FENCE = re.compile(r"(?P<mark><!-- docs-test:[^>]*-->\n)?```(?P<lang>\w*)\n(?P<body>.*?)```", re.S)

stages = load_script("docs/tools/stages.py", "docs_stages")
reference = load_script("docs/tools/config_reference.py", "docs_config_reference")


Block = tuple[Path, str, str, str]  # file, language, mark, body


def blocks(lang: str, files: list[Path] = MARKDOWN) -> list[Block]:
    """``(file, lang, mark, body)`` of every fenced block of ``lang`` in ``files``."""
    out = []
    for path in files:
        for m in FENCE.finditer(path.read_text(encoding="utf-8")):
            if m.group("lang") == lang:
                out.append((path, lang, m.group("mark") or "", m.group("body")))
    return out


def _id(item: Block) -> str:
    path, _, _, body = item
    return f"{path.relative_to(ROOT)}:{body.strip().splitlines()[0][:50]}"


# -- the README ---------------------------------------------------------------------------


def test_readme_is_a_front_page() -> None:
    text = README.read_text(encoding="utf-8")
    assert len(text.splitlines()) <= 250
    for target in re.findall(r"\]\(([^)\s#]+)(?:#[^)]*)?\)", text):
        if not re.match(r"^[a-z]+:", target):
            assert (ROOT / target).exists(), f"README links to {target}, which does not exist"


def test_readme_stage_table_is_the_summaries() -> None:
    assert stages.readme_block(README.read_text(encoding="utf-8")) == stages.table(ROOT), (
        "README.md's stage table differs from the committed summaries: run "
        "python docs/tools/stages.py --write"
    )


def test_stage_table_follows_its_summary_files(tmp_path: Path) -> None:
    """A changed figure changes the table; a row is added by pointing at a summary file."""
    summary = "results/leaderboard_paper/acrobot/summary.csv"
    (tmp_path / summary).parent.mkdir(parents=True)
    text = (ROOT / summary).read_text(encoding="utf-8")
    (tmp_path / summary).write_text(text.replace("45.2792", "41.2792"), encoding="utf-8")
    twin = tmp_path / "results/leaderboard_twin/pendubot/summary.csv"
    twin.parent.mkdir(parents=True)
    twin.write_text("controller,uptime_mean,uptime_std\nvimppi-robust,40.5,1.25\n")
    rows = [
        {**row, "ours": {**row["ours"], "summary": summary}}
        for row in stages.load_stages()
        if row.get("ours", {}).get("summary") == summary
    ]
    assert len(rows) == 1
    hardware = next(
        r
        for r in stages.load_stages()
        if r["robot"] == "pendubot" and r["stage"].startswith("hardware")
    )
    hardware.pop("pending", None)
    hardware["ours"] = {
        "summary": "results/leaderboard_twin/pendubot/summary.csv",
        "row": "vimppi-robust",
        "format": "{uptime_mean:.2f} +- {uptime_std:.2f} s uptime",
    }
    import yaml

    path = tmp_path / "stages.yaml"
    path.write_text(yaml.safe_dump({"stages": [*rows, hardware]}), encoding="utf-8")
    table = stages.table(tmp_path, path)
    assert "[41.28 +- 2.01 s uptime" in table and "45.28 +- 2.01" not in table
    assert "[40.50 +- 1.25 s uptime](results/leaderboard_twin/pendubot/summary.csv)" in table
    assert "42.93 s uptime, acados NMPC" in table  # the published figure stays beside it
    twin.write_text("controller,uptime_mean,uptime_std\nvimppi,40.5,1.25\n")
    with pytest.raises(stages.StageTableError, match="no row for controller 'vimppi-robust'"):
        stages.table(tmp_path, path)


def test_stage_table_published_figures_are_the_best_published_rows() -> None:
    table = stages.table(ROOT)
    assert "48.03 +- 0.90 s uptime, VIMPPI-AR-EAPO (VIMPPI paper, Table II" in table
    assert "38.60 +- 2.51 s uptime, VIMPPI (VIMPPI paper, Table III" in table
    assert "0.913 overall, AR-EAPO (iros2024 policy)" in table
    assert "0.751 overall, History SAC" in table
    assert "0.682 RealAI score, History SAC" in table and "0.655 RealAI score" in table


# -- commands -------------------------------------------------------------------------------


def _console_scripts() -> dict[str, str]:
    """``vimppi-X`` -> the script it runs, from setup.py."""
    text = (ROOT / "setup.py").read_text(encoding="utf-8")
    return {
        name: f"scripts/{module}.py"
        for name, module in re.findall(
            r'"(vimppi-[\w-]+) = vimppi_controller\.cli\.(\w+):main"', text
        )
    }


def commands(body: str) -> list[list[str]]:
    """The commands of a shell block: continuations joined, comments dropped, ``&&`` split,
    leading ``VAR=value``, ``taskset -c N`` and ``nice -n N`` removed."""
    out = []
    for line in body.replace("\\\n", " ").splitlines():
        try:
            tokens = shlex.split(line, comments=True)
        except ValueError as err:
            raise AssertionError(f"cannot parse {line!r}: {err}") from None
        command: list[str] = []
        for token in [*tokens, "&&"]:
            if token != "&&":
                command.append(token)
                continue
            while command and re.match(r"^[A-Z_][A-Z0-9_]*=", command[0]):
                command.pop(0)
            for prefix, n in (("taskset", 3), ("nice", 3)):
                if command[:1] == [prefix]:
                    command = command[n:]
            if command:
                out.append(command)
            command = []
    return out


_HELP: dict[str, str] = {}


def script_help(script: str) -> str:
    """``script --help``, run in this process (the scripts' ``main(argv)``)."""
    if script not in _HELP:
        module = load_script(script, "docs_help_" + re.sub(r"\W", "_", script))
        out = io.StringIO()
        with contextlib.redirect_stdout(out), pytest.raises(SystemExit):
            module.main(["--help"])
        _HELP[script] = out.getvalue()
    return _HELP[script]


def _repo_paths(token: str) -> list[str]:
    """The repository paths a token names (``{robot}`` / ``<robot>`` for both robots)."""
    value = token.split("=", 1)[-1].split(":", 1)[-1] if token.startswith("--") else token
    if not re.match(r"^(configs|scripts|results|docs)/.+\.\w+$", value):
        return []
    return sorted({re.sub(r"\{robot\}|<robot>", r, value) for r in ("pendubot", "acrobot")})


def check_command(command: list[str]) -> None:
    """A project command names a script, options and repository files that exist."""
    exe, args = command[0], command[1:]
    script = None
    if exe == "python" and args and args[0].endswith(".py"):
        script, args = args[0], args[1:]
    elif exe in _console_scripts():
        script = _console_scripts()[exe]
    elif exe == "cp":
        sources = [a for a in args if not a.startswith("-")][:-1]
        for src in sources:
            if src.startswith("vimppi/"):
                assert (ROOT / src[len("vimppi/") :]).exists(), f"cp source {src} is missing"
        return
    if script is None:
        return  # pip, cd, ray, mkdocs, the official harness's scripts: not this project's
    if not (ROOT / script).is_file():
        if script.startswith(("scripts/", "results/")):
            raise AssertionError(f"{script} does not exist")
        return  # a script of the official checkout (calculate_leaderboard_score.py)
    for token in args:
        for path in _repo_paths(token):
            assert (ROOT / path).exists(), f"{' '.join(command)}: {path} does not exist"
    if script.startswith("results/"):
        return  # a measurement script kept with its results
    help_text = script_help(script)
    for token in args:
        if token.startswith("--"):
            option = token.split("=", 1)[0]
            assert re.search(rf"(?<![\w-]){re.escape(option)}(?![\w-])", help_text), (
                f"{script} has no option {option} (in: {' '.join(command)})"
            )


SHELL = blocks("bash")


@pytest.mark.parametrize("item", SHELL, ids=[_id(b) for b in SHELL])
def test_shell_examples_name_what_exists(item: Block) -> None:
    for command in commands(item[3]):
        check_command(command)


def test_the_command_check_can_fail() -> None:
    with pytest.raises(AssertionError, match="has no option --no-such-option"):
        check_command(["python", "scripts/simulate.py", "--no-such-option", "1"])
    with pytest.raises(AssertionError, match="does not exist"):
        check_command(["python", "scripts/simulate.py", "--config", "configs/nothing.yaml"])
    with pytest.raises(AssertionError, match="does not exist"):
        check_command(["python", "scripts/no_such_script.py"])
    assert commands("A=1 taskset -c 1 python x.py --a \\\n  --b  # note\ncd d && ls") == [
        ["python", "x.py", "--a", "--b"],
        ["cd", "d"],
        ["ls"],
    ]


PYTHON = blocks("python")


@pytest.mark.parametrize("item", PYTHON, ids=[_id(b) for b in PYTHON])
def test_python_examples_compile_and_import(item: Block) -> None:
    tree = ast.parse(item[3])
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module:
            module = importlib.import_module(node.module)
            for alias in node.names:
                assert hasattr(module, alias.name), f"{node.module} has no {alias.name}"
        elif isinstance(node, ast.Import):
            for alias in node.names:
                importlib.import_module(alias.name)


YAML = [b for b in blocks("yaml") if "extends:" in b[3]]


@pytest.mark.parametrize("item", YAML, ids=[_id(b) for b in YAML])
def test_yaml_examples_load(item: Block, tmp_path: Path) -> None:
    from vimppi_controller.config import load_config

    path = tmp_path / "example.yaml"
    path.write_text(item[3], encoding="utf-8")
    load_config(path)


RUN = [b for b in [*SHELL, *PYTHON] if RUN_MARK.match(b[2])]


def test_some_examples_run() -> None:
    assert len(RUN) >= 3


@pytest.mark.parametrize("item", RUN, ids=[_id(b) for b in RUN])
def test_marked_examples_run(item: Block, tmp_path: Path) -> None:
    path, lang, mark, body = item
    if RUN_MARK.match(mark).group("shared") and not SHARED.is_dir():
        pytest.skip(f"needs {SHARED} (the shared fixtures), which is absent")
    body = re.sub(r"(?<![\w/.])runs/", f"{tmp_path}/runs/", body)
    if lang == "python":
        argv = [sys.executable, "-c", body]
    else:
        bash = shutil.which("bash")
        assert bash is not None
        argv = [bash, "-euo", "pipefail", "-c", body]
    done = subprocess.run(argv, cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, f"{path.relative_to(ROOT)}:\n{body}\n{done.stderr[-3000:]}"
    assert (tmp_path / "runs").is_dir()  # it wrote where the test pointed it


# -- the configuration reference ----------------------------------------------------------


def test_config_reference_describes_every_key() -> None:
    import dataclasses

    from vimppi_controller import config

    sections = reference.vimppi_sections()
    keys = set(reference.every_key(sections))
    expected = {
        f.name for f in dataclasses.fields(config.VIMPPIConfig) if f.name not in config.SECTIONS
    }
    for name, cls in config.SECTIONS.items():
        expected |= {f"{name}.{'lambda' if f.name == 'lambda_' else f.name}"
                     for f in dataclasses.fields(cls)}  # fmt: skip
    assert keys == expected
    undocumented = {s.name: s.undocumented for s in sections if s.undocumented}
    assert not undocumented, f"config keys without a description: {undocumented}"
    text = reference.render(sections)
    assert "| `mppi.lambda` | `float` | `50.0` | temperature of the softmax weights" in text
    assert "| `mppi.terminal_coeff` | `float` | `1000000.0` | (with `P`)" in text
    assert "| `warm_start.name` | `str` | `zero` |" in text


def test_config_reference_parser_reads_shared_entries() -> None:
    text, entries = reference.split_docstring(
        """Summary.

        Attributes:
            a, b: both of them,
                over two lines.
            c: the third.
        """
    )
    assert text == "Summary."
    assert entries == {"a": "both of them, over two lines.", "b": "both of them, over two lines.",
                       "c": "the third."}  # fmt: skip
