"""Typed configuration: nested dataclasses filled from YAML files and ``key.sub=value`` overrides.

Every stage owns one dataclass (``SimConfig``, ``MapperConfig``, ``PlannerConfig``, ...); an experiment config
nests them. A key that does not exist or a value of the wrong type is a :class:`SymnavError` naming the key.
"""

from __future__ import annotations

import dataclasses
import types
import typing
from pathlib import Path
from typing import Any, TypeVar

import yaml

from symnav.errors import SymnavError

T = TypeVar("T")
KINDS = {int: "an integer", float: "a number", str: "a string", bool: "true or false"}  # for the error's sentence


def to_dict(cfg: Any) -> dict:
    """A JSON-ready dict of a (nested) dataclass; tuples become lists."""
    return _plain(dataclasses.asdict(cfg))


def _plain(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


def from_dict(cls: type[T], data: dict, where: str = "") -> T:
    """Build dataclass ``cls`` from ``data``, recursing into nested dataclass fields."""
    if not isinstance(data, dict):
        raise SymnavError(f"config section '{where or cls.__name__}' must be a mapping, got {data!r}.")
    hints = typing.get_type_hints(cls)
    names = {f.name for f in dataclasses.fields(cls) if f.init}
    kwargs = {}
    for key, value in data.items():
        path = f"{where}.{key}" if where else key
        if key not in names:
            raise SymnavError(f"config key '{path}' does not exist; valid keys here: {', '.join(sorted(names))}.")
        kwargs[key] = _coerce(hints[key], value, path)
    return cls(**kwargs)


def _coerce(hint: Any, value: Any, path: str) -> Any:
    origin = typing.get_origin(hint)
    if dataclasses.is_dataclass(hint):
        return from_dict(hint, value, path)
    if origin in (typing.Union, types.UnionType):
        options = [a for a in typing.get_args(hint) if a is not type(None)]
        if value is None:
            return None
        return _coerce(options[0], value, path)
    if origin is tuple:
        if not isinstance(value, list | tuple):
            raise SymnavError(f"config key '{path}' must be a list, got {value!r}.")
        return tuple(_coerce(typing.get_args(hint)[0], v, path) for v in value)
    if origin is typing.Literal:
        if value not in typing.get_args(hint):
            raise SymnavError(f"config key '{path}' must be one of {list(typing.get_args(hint))}, got {value!r}.")
        return value
    if hint is float and isinstance(value, int) and not isinstance(value, bool):
        return float(value)
    if hint is float and isinstance(value, str):  # YAML 1.1 reads 5e-05 (no dot) as a string
        try:
            return float(value)
        except ValueError:
            pass
    if hint in KINDS and (not isinstance(value, hint) or (hint is int and isinstance(value, bool))):
        raise SymnavError(f"config key '{path}' must be {KINDS[hint]}, got {value!r}.")
    return value


def apply_overrides(data: dict, overrides: list[str]) -> dict:
    """Apply ``a.b=value`` strings (values parsed as YAML scalars) to a nested dict, in place."""
    for item in overrides:
        key, sep, raw = item.partition("=")
        if not sep or not key:
            raise SymnavError(f"override '{item}' is not of the form key.sub=value.")
        node = data
        *parents, leaf = key.split(".")
        for part in parents:
            node = node.setdefault(part, {})
        node[leaf] = yaml.safe_load(raw)
    return data


def load_config(
    cls: type[T], path: str | Path | None = None, overrides: list[str] | None = None, base: T | None = None
) -> T:
    """``cls`` from its defaults (or from ``base``, e.g. a network's preset), then the YAML file at ``path``, then
    ``overrides``."""
    data = to_dict(cls() if base is None else base)
    if path is not None:
        _merge(data, read_yaml(path), str(path))
    apply_overrides(data, overrides or [])
    return from_dict(cls, data)


def read_yaml(path: str | Path) -> object:
    """The YAML document of file ``path`` (empty: ``{}``), or one sentence naming the file and where it stops
    parsing, without the YAML scanner's own text."""
    try:
        text = Path(path).read_text()
    except (OSError, UnicodeDecodeError) as exc:
        raise SymnavError(f"config file '{path}' cannot be read ({getattr(exc, 'strerror', None) or exc}); give a "
                          "readable YAML file.") from None
    try:
        return yaml.safe_load(text) or {}
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark is not None else ""
        raise SymnavError(f"config file '{path}' is not YAML (it stops parsing{where}); give a YAML file of "
                          "settings (key: value lines).") from None


def _merge(base: dict, update: dict, where: str) -> None:
    if not isinstance(update, dict):
        raise SymnavError(f"config file '{where}' must hold a mapping at its top level.")
    for key, value in update.items():
        if isinstance(value, dict) and isinstance(base.get(key), dict):
            _merge(base[key], value, where)
        else:
            base[key] = value
