"""YAML -> frozen typed dataclasses, with dotted command-line overrides (docs/design.md, "Configuration").

    raw = load_yaml("cfg/anymal_d_arm.yaml")            # follows `base:` chains, deep-merged
    raw = apply_overrides(raw, ["env.sim.num_envs=64"])  # values parsed as YAML
    cfg = from_dict(TaskCfg, raw)                        # strict: unknown keys and wrong types fail

Every error names the dotted path and, for unknown keys or choices, the closest valid names. Loaded
configs are frozen dataclasses whose sequences are tuples and whose mappings are read-only, so nothing
mutates a loaded config; ``to_dict`` turns one back into plain YAML-able data (the resolved config saved
with every run).
"""

from __future__ import annotations

import copy
import dataclasses
import difflib
import os
import re
import types
from collections.abc import Mapping, Sequence
from typing import Any, Literal, Union, get_args, get_origin, get_type_hints

import yaml

BASE_KEY = "base"  # a YAML file may start with `base: other.yaml` (relative path): a short diff over it


class _Loader(yaml.SafeLoader):
    """YAML with YAML 1.2 floats: PyYAML's 1.1 rules read ``5e-4`` (no dot) as a string."""


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
                  |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
                  |\.[0-9_]+(?:[eE][-+]?[0-9]+)?
                  |[-+]?\.(?:inf|Inf|INF)
                  |\.(?:nan|NaN|NAN))$""", re.X),
    list("-+0123456789."),
)


def yaml_load(text):
    """Parse YAML text (or a file object) with the loader above."""
    return yaml.load(text, Loader=_Loader)


class ConfigError(ValueError):
    """A config file, override or value that does not fit the schema."""


def closest(name: str, choices: Sequence[str], n: int = 3) -> list[str]:
    """The valid names closest to ``name`` (may be empty)."""
    return difflib.get_close_matches(str(name), [str(c) for c in choices], n=n, cutoff=0.4)


def _unknown(kind: str, name: str, path: str, choices: Sequence[str]) -> ConfigError:
    where = f" in '{path}'" if path else ""
    hint = closest(name, choices)
    hint_txt = f"; did you mean {' or '.join(repr(h) for h in hint)}?" if hint else ""
    return ConfigError(f"unknown {kind} '{name}'{where}{hint_txt} (valid: {', '.join(sorted(map(str, choices)))})")


# ----------------------------------------------------------------------------------------- YAML files
def read_yaml_file(path: str):
    """The parsed contents of a YAML file; a syntax error is a one-line ``ConfigError`` naming the file and the
    line (and column) where the parser stopped."""
    with open(path) as f:
        try:
            return yaml_load(f)
        except yaml.YAMLError as err:
            mark = getattr(err, "problem_mark", None)
            where = f", line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
            problem = getattr(err, "problem", None) or str(err).strip().splitlines()[0]
            raise ConfigError(f"{path}{where}: not valid YAML ({problem})") from None


def load_yaml(path: str) -> dict:
    """Load a YAML mapping, resolving ``base:`` (relative to the file) recursively and deep-merging."""
    data = read_yaml_file(path) or {}
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: the top level must be a mapping, got {type(data).__name__}")
    base = data.pop(BASE_KEY, None)
    if base is None:
        return data
    return deep_merge(load_yaml(os.path.join(os.path.dirname(path), base)), data)


def deep_merge(base: dict, diff: Mapping) -> dict:
    """``base`` updated by ``diff``: mappings merge key by key, ``null`` removes a mapping entry of the
    base (e.g. a reward group), anything else replaces."""
    out = copy.deepcopy(base)
    for key, value in diff.items():
        if value is None and isinstance(out.get(key), Mapping):
            del out[key]
        elif isinstance(value, Mapping) and isinstance(out.get(key), Mapping):
            out[key] = deep_merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


# ------------------------------------------------------------------------------------------ overrides
def parse_override(text: str) -> tuple[list[str], Any]:
    """``"a.b.c=value"`` -> (["a", "b", "c"], YAML-parsed value)."""
    if "=" not in text:
        raise ConfigError(f"override '{text}' is not of the form key.path=value")
    key, value = text.split("=", 1)
    if not key or any(not part for part in key.split(".")):
        raise ConfigError(f"override '{text}' has an empty key")
    try:
        parsed = yaml_load(value) if value != "" else ""
    except yaml.YAMLError as err:
        raise ConfigError(f"override '{text}': the value is not valid YAML ({err})") from None
    return key.split("."), parsed


def apply_overrides(raw: dict, overrides: Sequence[str]) -> dict:
    """Apply dotted overrides to a raw config mapping; every key on the path must already exist, except a
    new entry of a term list given whole: ``env.rewards.<group>.terms.<name>={weight: w, params: {...}}``,
    ``env.observations.groups.<group>.<name>={func: f, params: {...}}``, ``env.commands.terms.<name>={cls:
    C, params: {...}}``, ``env.terminations.terms.<name>={func: f, params: {...}}``,
    ``env.randomization.terms.<name>={mode: m, func: f, params: {...}}`` (the managers then check that the
    function or class exists, naming the closest)."""
    out = copy.deepcopy(raw)
    for text in overrides:
        keys, value = parse_override(text)
        node = out
        for depth, key in enumerate(keys):
            path = ".".join(keys[:depth])
            if not isinstance(node, dict):
                raise ConfigError(f"override '{text}': '{path}' is a value, not a section")
            last = depth == len(keys) - 1
            # a new entry of a term list: rewards.<g>.terms.<name>, commands.terms.<name>, observations.groups.<g>.<name>
            term_list = depth > 0 and keys[depth - 1] == "terms" or depth > 1 and keys[depth - 2] == "groups"
            new_term = last and term_list and isinstance(value, dict)
            if key not in node and not new_term:
                raise _unknown("key", key, path, list(node))
            if last:
                node[key] = value
            else:
                node = node[key]
    return out


# ---------------------------------------------------------------------------------- typed conversion
def from_dict(cls: type, data: Any, path: str = "") -> Any:
    """Build the frozen dataclass ``cls`` from plain data, checking every key and type."""
    if not isinstance(data, Mapping):
        raise ConfigError(f"'{path or cls.__name__}' must be a mapping, got {_show(data)}")
    hints = get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
    for key in data:
        if key not in fields:
            raise _unknown("key", key, path or cls.__name__, list(fields))
    kwargs = {}
    for name, field in fields.items():
        sub = f"{path}.{name}" if path else name
        if name in data:
            kwargs[name] = _convert(hints[name], data[name], sub)
        elif field.default is dataclasses.MISSING and field.default_factory is dataclasses.MISSING:
            raise ConfigError(f"missing required key '{sub}'")
    try:
        return cls(**kwargs)
    except (TypeError, ValueError) as err:  # __post_init__ validation
        raise ConfigError(f"'{path or cls.__name__}': {err}") from None


def _show(value: Any) -> str:
    return f"{value!r} ({type(value).__name__})"


def _convert(tp: Any, value: Any, path: str) -> Any:
    """Check ``value`` against the annotation ``tp`` and return its frozen typed form."""
    origin, args = get_origin(tp), get_args(tp)
    if tp is Any:
        return value
    if origin in (Union, types.UnionType):
        if value is None and type(None) in args:
            return None
        errors = []
        for arg in (a for a in args if a is not type(None)):
            try:
                return _convert(arg, value, path)
            except ConfigError as err:
                errors.append(str(err))
        raise ConfigError(f"'{path}' matches none of {tp}: " + "; ".join(errors))
    if origin is Literal:
        if value not in args:
            raise _unknown("choice", value, path, list(args))
        return value
    if dataclasses.is_dataclass(tp):
        return from_dict(tp, value, path)
    if origin in (tuple, Sequence, list):
        return _convert_sequence(tp, origin, args, value, path)
    if origin in (dict, Mapping):
        if not isinstance(value, Mapping):
            raise ConfigError(f"'{path}' expects a mapping, got {_show(value)}")
        key_t, val_t = args or (str, Any)
        return types.MappingProxyType(
            {_convert(key_t, k, f"{path}.{k}"): _convert(val_t, v, f"{path}.{k}") for k, v in value.items()}
        )
    return _convert_scalar(tp, value, path)


def _convert_sequence(tp: Any, origin: Any, args: tuple, value: Any, path: str) -> tuple:
    if not isinstance(value, (list, tuple)):
        raise ConfigError(f"'{path}' expects a list, got {_show(value)}")
    if origin is tuple and args and args[-1] is not Ellipsis:
        if len(value) != len(args):
            raise ConfigError(f"'{path}' expects {len(args)} values, got {len(value)}")
        return tuple(_convert(a, v, f"{path}[{i}]") for i, (a, v) in enumerate(zip(args, value)))
    item_t = args[0] if args else Any
    return tuple(_convert(item_t, v, f"{path}[{i}]") for i, v in enumerate(value))


def _convert_scalar(tp: Any, value: Any, path: str) -> Any:
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(f"'{path}' expects a float, got {_show(value)}")
        return float(value)
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(f"'{path}' expects an int, got {_show(value)}")
        return value
    if tp is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"'{path}' expects true or false, got {_show(value)}")
        return value
    if tp is str:
        if not isinstance(value, str):
            raise ConfigError(f"'{path}' expects a string, got {_show(value)}")
        return value
    if tp is type(None):
        if value is not None:
            raise ConfigError(f"'{path}' expects null, got {_show(value)}")
        return None
    raise TypeError(f"config schema: unsupported annotation {tp!r} at '{path}'")


# ------------------------------------------------------------------------------------------- output
def to_dict(obj: Any) -> Any:
    """Plain (YAML-able) data of a loaded config."""
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {f.name: to_dict(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, Mapping):
        return {k: to_dict(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_dict(v) for v in obj]
    return obj


ABSENT = object()
"""The value ``dict_diff`` reports for a key that only the other mapping has."""


def dict_diff(old: Mapping, new: Mapping, prefix: str = "") -> list[tuple[str, Any, Any]]:
    """``(dotted.key, old value, new value)`` for every leaf that differs between two nested mappings
    (``ABSENT`` for a key only one side has); mappings are compared key by key, anything else whole."""
    out = []
    for key in list(old) + [k for k in new if k not in old]:
        path = f"{prefix}{key}"
        a, b = old.get(key, ABSENT), new.get(key, ABSENT)
        if isinstance(a, Mapping) and isinstance(b, Mapping):
            out += dict_diff(a, b, f"{path}.")
        elif a != b:
            out.append((path, a, b))
    return out


def config_diff(old: Mapping, new: Mapping) -> list[str]:
    """``dict_diff`` of two plain configs as ``"dotted.key: old -> new"`` lines (values as one-line YAML)."""
    return [f"{path}: {one_line_yaml(a)} -> {one_line_yaml(b)}" for path, a, b in dict_diff(old, new)]


def one_line_yaml(value: Any) -> str:
    """One-line YAML of a config value (``<absent>`` for a missing key)."""
    if value is ABSENT:
        return "<absent>"
    text = yaml.safe_dump(value, default_flow_style=True, width=float("inf")).strip()
    return text.removesuffix("\n...").removesuffix("...").strip()


def dump_yaml(obj: Any) -> str:
    """The resolved config as YAML text (keys in schema order)."""
    return yaml.safe_dump(to_dict(obj), sort_keys=False, default_flow_style=None, width=110)


def replace(obj: Any, **changes: Any) -> Any:
    """A copy of a frozen config with some fields changed (configs are never mutated in place)."""
    return dataclasses.replace(obj, **changes)

