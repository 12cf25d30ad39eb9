"""The configuration reference, generated from the config dataclasses themselves.

Every YAML key of a config is a field of a frozen dataclass; its type and default
come from the field, its description from the class's docstring (a Google-style
``Attributes:`` entry, possibly shared: ``lambda_min, lambda_max: ...``). A key
that has no entry of its own but is named in another entry or in the class's text
is described there, and the table says where. ``undocumented`` lists the keys that
are described nowhere: the manual's build fails on them for the VIMPPI config
(``docs/tools/hooks.py``), so a new key cannot ship without its description.

    python docs/tools/config_reference.py        # print the reference (Markdown)
"""

from __future__ import annotations

import dataclasses
import inspect
import math
import re
import sys
import types
import typing
from collections.abc import Iterator
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[2]

#: ``name: text`` or ``a, b, c: text`` at the start of an ``Attributes:`` entry.
_ENTRY = re.compile(r"^(?P<names>[A-Za-z_][A-Za-z0-9_]*(?:\s*,\s*[A-Za-z_][A-Za-z0-9_]*)*)\s*:\s?")


class Key(typing.NamedTuple):
    """One YAML key of a section."""

    key: str  # as written in YAML (``lambda``, not ``lambda_``)
    field: str  # the dataclass field
    type: str
    default: str
    description: str  # Markdown
    documented: bool  # described somewhere in the class's docstring


class Section(typing.NamedTuple):
    """One dataclass: a YAML section (``mppi``) or the top level (``""``)."""

    name: str
    cls: type
    text: str  # the docstring without its Attributes block (Markdown)
    keys: tuple[Key, ...]

    @property
    def undocumented(self) -> list[str]:
        return [k.key for k in self.keys if not k.documented]


def split_docstring(doc: str) -> tuple[str, dict[str, str]]:
    """``(text, entries)``: the docstring's prose and its ``Attributes:`` entries by field.

    An entry naming several fields (``a, b: text``) gives each the same text.
    """
    lines = inspect.cleandoc(doc or "").splitlines()
    prose: list[str] = []
    entries: dict[str, str] = {}
    i = 0
    while i < len(lines):
        if lines[i].strip() != "Attributes:":
            prose.append(lines[i])
            i += 1
            continue
        i += 1
        current: list[str] | None = None
        names: list[str] = []
        while i < len(lines) and (not lines[i].strip() or lines[i].startswith(" ")):
            line = lines[i]
            body = line.strip()
            indent = len(line) - len(line.lstrip())
            match = _ENTRY.match(body) if indent <= 4 else None
            if match and indent <= 4:
                if current is not None:
                    for n in names:
                        entries[n] = " ".join(current)
                names = [n.strip() for n in match.group("names").split(",")]
                current = [body[match.end() :]]
            elif current is not None and body:
                current.append(body)
            i += 1
        if current is not None:
            for n in names:
                entries[n] = " ".join(current)
    text = "\n".join(prose).strip()
    return text, entries


def type_name(hint: Any) -> str:
    """A short spelling of a type hint (``tuple[float, float]``, ``str | None``)."""
    origin = typing.get_origin(hint)
    args = typing.get_args(hint)
    if origin in (typing.Union, types.UnionType):
        return " | ".join(type_name(a) for a in args)
    if origin is not None:
        name = getattr(origin, "__name__", str(origin))
        inner = ", ".join("..." if a is Ellipsis else type_name(a) for a in args)
        return f"{name}[{inner}]"
    if hint is type(None):
        return "None"
    return getattr(hint, "__name__", str(hint))


def default_text(value: Any) -> str:
    """A default as it would be written in YAML."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        if value == math.pi:
            return "pi (3.141592653589793)"
        return repr(value)
    if isinstance(value, tuple):
        return "[" + ", ".join(default_text(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{}" if not value else repr(value)
    return str(value)


def _field_default(f: dataclasses.Field) -> Any:
    if f.default is not dataclasses.MISSING:
        return f.default
    if f.default_factory is not dataclasses.MISSING:
        return f.default_factory()
    return dataclasses.MISSING


def describe(cls: type, name: str, yaml_name: Any = None, skip: set[str] = frozenset()) -> Section:
    """The section for dataclass ``cls``; ``yaml_name(field) -> key``, fields in ``skip``
    (sub-sections) left out."""
    yaml_name = yaml_name or (lambda n: n)
    text, entries = split_docstring(cls.__doc__ or "")
    hints = typing.get_type_hints(cls)
    keys = []
    for f in dataclasses.fields(cls):
        if f.name in skip:
            continue
        key = yaml_name(f.name)
        if f.name in entries:
            description, documented = entries[f.name], True
        else:
            owner = next((n for n, t in entries.items() if names_in_code(t) & {key, f.name}), None)
            if owner is not None:
                description = f"(with `{yaml_name(owner)}`) {entries[owner]}"
                documented = True
            elif names_in_code(text) & {key, f.name}:
                description, documented = "described in the section's text", True
            else:
                description, documented = "", False
        default = _field_default(f)
        keys.append(
            Key(
                key=key,
                field=f.name,
                type=type_name(hints[f.name]),
                default="required" if default is dataclasses.MISSING else default_text(default),
                description=rst_to_md(description),
                documented=documented,
            )
        )
    return Section(name=name, cls=cls, text=rst_to_md(text), keys=tuple(keys))


def names_in_code(text: str) -> set[str]:
    """The identifiers inside the ````code```` spans of ``text``."""
    spans = re.findall(r"``(.+?)``", text)
    return {w for span in spans for w in re.findall(r"[A-Za-z_][A-Za-z0-9_]*", span)}


def rst_to_md(text: str) -> str:
    """Docstring markup to Markdown: ````x```` -> `` `x` ``; table pipes escaped."""
    return re.sub(r"``(.+?)``", r"`\1`", text).replace("|", "\\|")


def vimppi_sections() -> list[Section]:
    """The VIMPPI controller's config: the top-level keys, then each section."""
    from vimppi_controller import config

    def yaml_name(n: str) -> str:
        return "lambda" if n == "lambda_" else n

    out = [describe(config.VIMPPIConfig, "", yaml_name, skip=set(config.SECTIONS))]
    out += [describe(cls, name, yaml_name) for name, cls in config.SECTIONS.items()]
    return out


def training_sections() -> list[Section]:
    """The AR-EAPO training config (``scripts/train_ar_eapo.py --config``)."""
    from ar_eapo_policy import training

    sections = {"env", "algorithm", "policy"}
    out = [describe(training.TrainConfig, "", skip=sections)]
    for name in ("env", "algorithm", "policy"):
        hint = typing.get_type_hints(training.TrainConfig)[name]
        out.append(describe(hint, name))
    return out


def render(sections: list[Section], level: int = 3) -> str:
    """Markdown: per section a heading, its text and a table of its keys."""
    lines: list[str] = []
    for s in sections:
        title = f"`{s.name}:`" if s.name else "Top level"
        where = f"`{s.cls.__module__}.{s.cls.__qualname__}`"
        lines += [f"{'#' * level} {title}", "", f"From {where}.", ""]
        if s.text:
            lines += [s.text, ""]
        lines += ["| key | type | default | description |", "|---|---|---|---|"]
        for k in s.keys:
            key = f"{s.name}.{k.key}" if s.name else k.key
            # a pipe inside a code span does not split a cell (Python-Markdown's tables)
            lines.append(f"| `{key}` | `{k.type}` | `{k.default}` | {k.description} |")
        lines.append("")
        if s.undocumented:
            lines += [
                f"Keys without a description have none in {where}'s docstring: "
                + ", ".join(f"`{k}`" for k in s.undocumented)
                + ".",
                "",
            ]
    return "\n".join(lines)


def every_key(sections: list[Section]) -> Iterator[str]:
    """``section.key`` (or ``key`` at the top level) for every key."""
    for s in sections:
        for k in s.keys:
            yield f"{s.name}.{k.key}" if s.name else k.key


if __name__ == "__main__":
    sys.path.insert(0, str(ROOT))
    print(render(vimppi_sections()))
