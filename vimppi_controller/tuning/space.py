"""Search spaces: YAML data naming config keys (the dotted keys of ``--set``) and their ranges.

A space file::

    description: what this space is for
    robot: acrobot                # optional; must match --robot
    base: acrobot                 # config name or path (relative to this file); default the robot's
    fixed: [samples=1024]         # overrides of every trial and of the base (the protocol)
    params:
      mppi.lambda: {low: 10.0, high: 1.0e5, log: true}
      mppi.sigma: {low: 0.1, high: 0.6}          # a scalar fills both joints
      mppi.Q[0]: {low: 1.0, high: 100.0, log: true}   # one element of a vector key
      mppi.horizon: {low: 12, high: 32, step: 4}      # int keys are sampled as integers
      detector.threshold: {choices: [0.01, 0.02, 0.04]}
      temperature: {choices: [fixed, adaptive], virtual: true}   # a switch, no config key
      mppi.ess_target: {low: 8.0, high: 200.0, log: true, when: {temperature: adaptive}}

Every parameter is ``low``/``high`` (optional ``log``, ``step``) or ``choices``.
``when: {OTHER: VALUE or [VALUES]}`` samples a parameter only when an earlier
parameter took one of those values (otherwise the base value holds). ``virtual``
parameters are switches for ``when`` only. A bad key, an empty or inverted range,
``log`` with a non-positive bound, or a bound the config rejects is a
``ConfigError`` naming the space file and the parameter.
"""

from __future__ import annotations

import dataclasses
import json
import math
import re
import typing
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from vimppi_controller import config as cfg
from vimppi_controller.config import ConfigError

_ELEMENT_RE = re.compile(r"^(?P<key>[A-Za-z_][\w.]*)\[(?P<index>\d+)\]$")
_PARAM_KEYS = frozenset({"low", "high", "log", "step", "choices", "when", "virtual"})
_TOP_KEYS = frozenset({"description", "robot", "controller", "base", "fixed", "params"})


@dataclasses.dataclass(frozen=True)
class Param:
    """One searched value.

    Attributes:
        name: as written in the space (``mppi.Q[0]``, ``lambda``, ``temperature``).
        key: the resolved dotted config key (``mppi.Q``), ``None`` for a virtual switch.
        index: element of a vector key, ``None`` for the whole value.
        kind: ``float`` | ``int`` | ``categorical``.
        low, high, log, step: the range (``float``/``int``).
        choices: the values (``categorical``).
        when: ``{other param name: allowed values}``.
    """

    name: str
    key: str | None
    index: int | None
    kind: str
    low: float | None = None
    high: float | None = None
    log: bool = False
    step: float | None = None
    choices: tuple[Any, ...] = ()
    when: tuple[tuple[str, tuple[Any, ...]], ...] = ()

    def active(self, values: Mapping[str, Any]) -> bool:
        """Whether the condition holds for the values sampled so far."""
        return all(name in values and values[name] in allowed for name, allowed in self.when)

    def suggest(self, trial: Any) -> Any:
        """The value an Optuna trial samples for this parameter."""
        if self.kind == "categorical":
            return trial.suggest_categorical(self.name, list(self.choices))
        if self.kind == "int":
            step = int(self.step) if self.step is not None else 1
            return trial.suggest_int(
                self.name, int(self.low), int(self.high), step=step, log=self.log
            )
        return trial.suggest_float(
            self.name, float(self.low), float(self.high), step=self.step, log=self.log
        )


@dataclasses.dataclass(frozen=True)
class SearchSpace:
    """A parsed, validated space (see the module docstring).

    Attributes:
        path: the space file (``None`` when built from a dict).
        robot: the robot the space is for.
        base: the base config (a project config name or a path), ``None`` for the robot's.
        fixed: overrides of every trial and of the base.
        params: the searched values in file order.
        base_values: the base's value of every searched key (``mppi.Q`` -> list), with
            ``fixed`` applied.
    """

    path: Path | None
    robot: str
    base: str | None
    fixed: tuple[str, ...]
    params: tuple[Param, ...]
    base_values: Mapping[str, Any]
    description: str = ""

    def base_config(self) -> cfg.VIMPPIConfig:
        return cfg.load_config(self.base, robot=self.robot, overrides=self.fixed)

    def overrides(self, values: Mapping[str, Any]) -> list[str]:
        """``key=value`` overrides (sorted by key) for sampled ``values`` (virtual ones left out).

        Element parameters of one vector key are folded into one override of the
        whole vector, starting from the base's value.
        """
        whole: dict[str, Any] = {}
        for p in self.params:
            if p.key is None or p.name not in values:
                continue
            if p.index is None:
                whole[p.key] = values[p.name]
            else:
                vec = list(whole.get(p.key, self.base_values[p.key]))
                vec[p.index] = values[p.name]
                whole[p.key] = vec
        return [f"{k}={_yaml_value(v)}" for k, v in sorted(whole.items())]

    def base_params(self) -> dict[str, Any]:
        """The base config as a point of the space: ``{name: value}`` for ``enqueue_trial``.

        Each parameter takes the base's value (an element of a vector key); a virtual
        switch takes its first choice under which every parameter it enables has a
        base value in range (``temperature: fixed`` when the base has a fixed
        ``lambda`` and no ``ess_target``); parameters whose condition does not hold
        are left out, as ``sample`` leaves them out. A base value outside its range,
        or a switch no choice of which fits the base, is a ``ConfigError`` saying so.
        """
        where = str(self.path) if self.path is not None else "search space"

        def value_of(p: Param) -> tuple[Any, str | None]:
            """The base's value of ``p`` and, when it does not fit the space, why."""
            value = self.base_values[p.key]
            if p.index is not None:
                value = value[p.index]
            elif isinstance(value, list | tuple):  # choices are scalars, like ranges
                if len(set(value)) != 1:
                    return value, "a vector of different values (search its elements)"
                value = value[0]  # a scalar fills both joints
            if p.kind == "categorical":
                ok = value in p.choices
                return value, None if ok else f"not among the choices {list(p.choices)}"
            if value is None or isinstance(value, bool) or not isinstance(value, int | float):
                return value, "not a number"
            if not p.low <= value <= p.high:
                return value, f"outside the range [{p.low:g}, {p.high:g}]"
            if p.kind == "int":
                step = int(p.step) if p.step is not None else 1
                if (int(value) - int(p.low)) % step:
                    return value, f"not on the grid {p.low:g} + {step} k"
            return value, None

        values: dict[str, Any] = {}
        for p in self.params:
            if not p.active(values):
                continue
            if p.key is not None:
                value, why = value_of(p)
                if why is not None:
                    raise ConfigError(
                        f"{where}: params.{p.name}: the base value {value!r} is {why}: widen "
                        "the space or run without the base as a trial"
                    )
                values[p.name] = int(value) if p.kind == "int" else value
                continue
            for choice in p.choices:
                enabled = [q for q in self.params if q.key is not None
                           and any(n == p.name and choice in a for n, a in q.when)]  # fmt: skip
                if all(value_of(q)[1] is None for q in enabled):
                    values[p.name] = choice
                    break
            else:
                raise ConfigError(
                    f"{where}: params.{p.name}: no choice of this switch fits the base "
                    "(each enables a parameter the base has no value in range for)"
                )
        return values

    def sample(self, trial: Any) -> dict[str, Any]:
        """Sample every active parameter in file order -> ``{name: value}``."""
        values: dict[str, Any] = {}
        for p in self.params:
            if p.active(values):
                values[p.name] = p.suggest(trial)
        return values


def _yaml_value(value: Any) -> str:
    """A value as YAML flow text that ``--set`` reads back as the same value."""
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else str(value)
    return json.dumps(value)


def flat_config(config: cfg.VIMPPIConfig) -> dict[str, Any]:
    """Every config value by dotted key (``mppi.lambda``, ``detector.name``, ``robot``)."""
    raw = cfg._asdict(config)
    out: dict[str, Any] = {}
    for key, value in raw.items():
        if key in cfg.SECTIONS:
            for name, v in value.items():
                out[f"{key}.{cfg._yaml_name(name)}"] = v
        else:
            out[key] = value
    return out


def _hint(key: str) -> Any:
    section, _, name = key.rpartition(".")
    cls = cfg.SECTIONS[section] if section else cfg.VIMPPIConfig
    hints = typing.get_type_hints(cls)
    field = "lambda_" if name == "lambda" else name
    return hints[field]


def resolve_key(name: str, where: str) -> tuple[str, int | None]:
    """``mppi.Q[0]`` -> ``("mppi.Q", 0)``; ``lambda`` -> ``("mppi.lambda", None)``."""
    index = None
    match = _ELEMENT_RE.match(name)
    key = name
    if match:
        key, index = match.group("key"), int(match.group("index"))
    try:
        parts = key.split(".") if "." in key else cfg._locate(key)
    except ConfigError as err:
        raise ConfigError(f"{where}: {err}") from None
    if len(parts) > 2:
        raise ConfigError(f"{where}: use section.key or a unique key, got {name!r}")
    if len(parts) == 2:
        section, field = parts
        if section not in cfg.SECTIONS:
            raise ConfigError(
                f"{where}: unknown section {section!r}; sections: {', '.join(cfg.SECTIONS)}"
            )
        names = [cfg._yaml_name(n) for n in cfg._field_names(cfg.SECTIONS[section])]
        if field not in names:
            raise ConfigError(
                f"{where}: unknown key {field!r} in section {section!r}; valid: {', '.join(names)}"
            )
    return ".".join(parts), index


def _override_for(space_base: Mapping[str, Any], key: str, index: int | None, value: Any) -> str:
    if index is None:
        return f"{key}={_yaml_value(value)}"
    vec = list(space_base[key])
    vec[index] = value
    return f"{key}={_yaml_value(vec)}"


def _number(value: Any, where: str) -> float:
    if isinstance(value, bool):
        raise ConfigError(f"{where}: expected a number, got {value!r}")
    try:
        return float(value)  # PyYAML reads 1e5 as a string
    except (TypeError, ValueError):
        raise ConfigError(f"{where}: expected a number, got {value!r}") from None


def _reject_unknown(raw: Mapping[str, Any], valid: frozenset[str], where: str, what: str) -> None:
    unknown = sorted(set(raw) - valid)
    if unknown:
        raise ConfigError(f"{where}: unknown {what} {unknown}; valid: {', '.join(sorted(valid))}")


def parse_param(name: str, raw: Any, where: str, base: Mapping[str, Any]) -> Param:
    """One ``params`` entry -> a ``Param`` (keys and types checked against the config)."""
    if not isinstance(raw, Mapping):
        raise ConfigError(f"{where}: expected a mapping such as {{low: 1, high: 10}}, got {raw!r}")
    _reject_unknown(raw, _PARAM_KEYS, where, "field(s)")
    virtual = raw.get("virtual", False)
    if not isinstance(virtual, bool):
        raise ConfigError(f"{where}: virtual must be true or false, got {virtual!r}")
    has_range = "low" in raw or "high" in raw
    if has_range == ("choices" in raw):
        raise ConfigError(f"{where}: give either low and high, or choices")
    if virtual:
        if "choices" not in raw:
            raise ConfigError(f"{where}: a virtual switch takes choices")
        key, index, hint = None, None, None
    else:
        key, index = resolve_key(name, where)
        hint = _hint(key)
        if index is not None:
            if typing.get_origin(hint) is not tuple:
                raise ConfigError(f"{where}: {key} is not a vector, so it has no element [{index}]")
            n = len(base[key])
            if index >= n:
                raise ConfigError(f"{where}: {key} has {n} elements, [{index}] is beyond them")
            hint = typing.get_args(hint)[0]
    when = _parse_when(raw.get("when"), where)
    if "choices" in raw:
        choices = raw["choices"]
        if not isinstance(choices, list) or not choices:
            raise ConfigError(f"{where}: choices must be a non-empty list, got {choices!r}")
        if any(k in raw for k in ("log", "step")):
            raise ConfigError(f"{where}: log and step apply to ranges, not choices")
        values = tuple(_plain(c) for c in choices)
        if len(set(map(json.dumps, values))) != len(values):
            raise ConfigError(f"{where}: choices list a value twice: {list(values)}")
        if any(isinstance(v, list) for v in values):
            raise ConfigError(
                f"{where}: choices must be scalars (Optuna stores them); search a vector by "
                "its elements (key[0], key[1]) or a scalar that fills it"
            )
        return Param(name, key, index, "categorical", choices=values, when=when)
    if "low" not in raw or "high" not in raw:
        raise ConfigError(f"{where}: a range needs both low and high")
    low, high = _number(raw["low"], f"{where}.low"), _number(raw["high"], f"{where}.high")
    if not low < high:
        raise ConfigError(f"{where}: low {low:g} must be below high {high:g}")
    log = raw.get("log", False)
    if not isinstance(log, bool):
        raise ConfigError(f"{where}: log must be true or false, got {log!r}")
    if log and low <= 0:
        raise ConfigError(f"{where}: a log range needs low > 0, got {low:g}")
    step = _number(raw["step"], f"{where}.step") if "step" in raw else None
    if step is not None and (step <= 0 or log):
        raise ConfigError(f"{where}: step must be positive and cannot go with log")
    if typing.get_origin(hint) is tuple and typing.get_args(hint) == (float, float):
        hint = float  # a scalar fills both joints, as in a config file
    kind = "int" if hint is int else "float"
    if hint not in (int, float, float | None, typing.Optional[float]):  # noqa: UP045
        raise ConfigError(f"{where}: {key} is not a number ({hint}); search it with choices")
    if kind == "int" and not (low.is_integer() and high.is_integer()):
        raise ConfigError(f"{where}: {key} is an integer key: give integer low and high")
    if kind == "int" and step is not None and not step.is_integer():
        raise ConfigError(f"{where}: {key} is an integer key: give an integer step")
    return Param(name, key, index, kind, low=low, high=high, log=log, step=step, when=when)


def _plain(value: Any) -> Any:
    if isinstance(value, str):
        try:
            return float(value) if re.fullmatch(r"[-+]?\d*\.?\d+[eE][-+]?\d+", value) else value
        except ValueError:  # pragma: no cover
            return value
    return value


def _parse_when(raw: Any, where: str) -> tuple[tuple[str, tuple[Any, ...]], ...]:
    if raw is None:
        return ()
    if not isinstance(raw, Mapping) or not raw:
        raise ConfigError(f"{where}.when: expected a mapping {{OTHER: VALUE}}, got {raw!r}")
    out = []
    for other, allowed in raw.items():
        values = allowed if isinstance(allowed, list) else [allowed]
        out.append((str(other), tuple(_plain(v) for v in values)))
    return tuple(out)


def load_space(
    source: str | Path | Mapping[str, Any],
    *,
    robot: str | None = None,
    controller: str = "vimppi",
    extra_fixed: Sequence[str] = (),
) -> SearchSpace:
    """Read and check a space file (or dict); ``robot`` must agree with the file's.

    ``extra_fixed``: overrides from the command line, applied after the file's ``fixed``.
    Every range is checked by loading the base config with each bound (and each
    choice), so a value the config would refuse is an error here, before any run.
    """
    path: Path | None = None
    if isinstance(source, Mapping):
        data = dict(source)
        name = "search space"
    else:
        path = Path(source)
        if not path.is_file():
            raise FileNotFoundError(f"search space {path} does not exist (see configs/tune/)")
        data = cfg.read_yaml_file(path) or {}
        name = str(path)
    if not isinstance(data, dict):
        raise ConfigError(f"{name}: expected a mapping with params at the top level")
    _reject_unknown(data, _TOP_KEYS, name, "key(s)")
    file_robot = data.get("robot")
    if robot is None:
        robot = file_robot
    if robot is None:
        raise ConfigError(f"{name}: no robot: give robot in the space or --robot")
    if file_robot is not None and file_robot != robot:
        raise ConfigError(f"{name} is a space for the {file_robot}, not the {robot}")
    if data.get("controller", controller) != controller:
        raise ConfigError(f"{name} is a space for {data['controller']!r}, not {controller!r}")
    base = data.get("base")
    if base is not None:
        base = str(base)
        beside = path.parent / base if path is not None else None
        if beside is not None and beside.is_file():
            base = str(beside)
    fixed = data.get("fixed") or []
    if not isinstance(fixed, list) or not all(isinstance(f, str) and "=" in f for f in fixed):
        raise ConfigError(f"{name}: fixed must be a list of KEY=VALUE overrides, got {fixed!r}")
    fixed = (*fixed, *extra_fixed)
    try:
        base_cfg = cfg.load_config(base, robot=robot, overrides=fixed)
    except ConfigError as err:
        raise ConfigError(f"{name}: base {base or robot} with fixed {list(fixed)}: {err}") from None
    base_values = flat_config(base_cfg)
    params_raw = data.get("params")
    if not isinstance(params_raw, Mapping) or not params_raw:
        raise ConfigError(f"{name}: params must be a non-empty mapping of config keys to ranges")
    fixed_keys = {resolve_key(f.split("=", 1)[0].strip(), f"{name}: fixed {f!r}")[0]: f
                  for f in fixed}  # fmt: skip
    params: list[Param] = []
    for pname, raw in params_raw.items():
        where = f"{name}: params.{pname}"
        p = parse_param(str(pname), raw, where, base_values)
        if p.key in fixed_keys:
            raise ConfigError(
                f"{where}: {p.key} is also fixed ({fixed_keys[p.key]!r}): search it or fix it"
            )
        seen = {q.name: q for q in params}
        for other, allowed in p.when:
            if other not in seen:
                raise ConfigError(f"{where}.when: {other!r} is not a parameter listed before it")
            if seen[other].kind != "categorical":
                raise ConfigError(f"{where}.when: {other!r} must be a choices parameter")
            bad = [v for v in allowed if v not in seen[other].choices]
            if bad:
                raise ConfigError(f"{where}.when: {bad} are not among {other}'s choices")
        if any((q.key, q.index) == (p.key, p.index) and p.key is not None for q in params):
            raise ConfigError(f"{where}: {p.key} is searched twice")
        params.append(p)
        if p.key is not None:
            probes = p.choices if p.kind == "categorical" else (p.low, p.high)
            for value in probes:
                value = int(value) if p.kind == "int" else value
                item = _override_for(base_values, p.key, p.index, value)
                try:
                    cfg.load_config(base, robot=robot, overrides=[*fixed, item])
                except ConfigError as err:
                    raise ConfigError(f"{where}: value {value!r} is refused: {err}") from None
    return SearchSpace(
        path=path,
        robot=robot,
        base=base,
        fixed=tuple(fixed),
        params=tuple(params),
        base_values=base_values,
        description=str(data.get("description") or ""),
    )


def changed_keys(space: SearchSpace, overrides: Sequence[str]) -> dict[str, Any]:
    """The dotted keys whose value ``overrides`` change from the base (with ``fixed``)."""
    base = space.base_values
    tuned = flat_config(
        cfg.load_config(space.base, robot=space.robot, overrides=[*space.fixed, *overrides])
    )
    return {k: v for k, v in tuned.items() if base.get(k) != v}


def config_yaml(space: SearchSpace, overrides: Sequence[str], header: Sequence[str] = ()) -> str:
    """A config file that ``extends:`` the base and holds only the changed keys.

    The base is named as ``load_config`` finds it: a project config by its file
    name, a file of one's own by its absolute path. ``fixed`` overrides are the
    evaluation protocol and are not written (the header lists them).
    """
    import yaml

    changed = changed_keys(space, overrides)
    nested: dict[str, Any] = {}
    for key, value in changed.items():
        section, _, name = key.rpartition(".")
        if section:
            nested.setdefault(section, {})[name] = value
        else:
            nested[key] = value
    if space.base is None:
        extends = f"{space.robot}.yaml"
    elif Path(space.base).is_file():
        extends = str(Path(space.base).resolve())
    else:
        extends = cfg.resolve_config_path(space.base).name
    lines = [f"# {h}" for h in header]
    body = yaml.safe_dump({"extends": extends, **nested}, sort_keys=False, default_flow_style=None)
    return "\n".join(lines) + ("\n" if lines else "") + body
