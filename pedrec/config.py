"""Typed YAML configuration shared by both command lines.

A config file is YAML (read with yaml.safe_load) that maps onto a dataclass schema. Features:
  * ``inherit: base.yaml`` (or a list) deep-merges the named files first (paths relative to the file);
  * ``--set key.path=value`` overrides, values parsed as YAML scalars/lists;
  * unknown keys, wrong types and out-of-range values raise ConfigError naming the file and dotted key.
Ranges and choices are declared on dataclass fields: ``field(default=1, metadata={"min": 0, "max": 9})``.
"""

from __future__ import annotations

import dataclasses
import os
import types
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, Literal, TypeVar, Union, get_args, get_origin, get_type_hints

import yaml

from pedrec.errors import InputError

T = TypeVar("T")
INHERIT_KEY = "inherit"


class ConfigError(InputError):
    """A config problem; the message starts with the source file and the dotted key path."""

    def __init__(self, source: str, key: str, message: str):
        self.source, self.key = source, key
        super().__init__(f"{source}: {key or '<root>'}: {message}", path=source)


# --- loading ----------------------------------------------------------------------------------


def read_yaml(path: str | os.PathLike) -> dict:
    """Read a YAML mapping with yaml.safe_load; errors name the file (and line for syntax errors)."""
    path = Path(path)
    if path.is_dir():
        raise ConfigError(str(path), "", "is a directory, expected a YAML config file")
    if not path.is_file():
        raise FileNotFoundError(f"{path}: config file not found")
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except UnicodeDecodeError as exc:
        raise ConfigError(str(path), "", f"not UTF-8 text (byte {exc.start}), not a YAML config") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}" if mark is not None else "?"
        raise ConfigError(str(path), "", f"invalid YAML at {where}: {getattr(exc, 'problem', exc)}") from None
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ConfigError(str(path), "", f"top level must be a mapping, got {type(data).__name__}")
    return data


def deep_merge(base: dict, override: Mapping) -> dict:
    """Recursively merge `override` into a copy of `base` (mappings merge, everything else replaces)."""
    out = dict(base)
    for k, v in override.items():
        if isinstance(v, Mapping) and isinstance(out.get(k), Mapping):
            out[k] = deep_merge(dict(out[k]), v)
        else:
            out[k] = v
    return out


def load_yaml_with_inheritance(path: str | os.PathLike, _seen: tuple[Path, ...] = ()) -> dict:
    """Read a YAML config, resolving its ``inherit:`` chain (cycles are an error)."""
    path = Path(path).resolve()
    if path in _seen:
        chain = " -> ".join(str(p) for p in _seen + (path,))
        raise ConfigError(str(path), INHERIT_KEY, f"inheritance cycle: {chain}")
    data = read_yaml(path)
    parents = data.pop(INHERIT_KEY, [])
    if isinstance(parents, str):
        parents = [parents]
    if not isinstance(parents, list) or not all(isinstance(p, str) for p in parents):
        raise ConfigError(str(path), INHERIT_KEY, "must be a file name or a list of file names")
    merged: dict = {}
    for parent in parents:
        merged = deep_merge(merged, load_yaml_with_inheritance(path.parent / parent, _seen + (path,)))
    return deep_merge(merged, data)


def parse_override(text: str) -> tuple[list[str], Any]:
    """'a.b.c=value' -> (['a','b','c'], parsed value). Values are YAML: 640, 0.5, true, [1,2], name."""
    if "=" not in text:
        raise ConfigError("--set", text, "expected key.path=value")
    key, raw = text.split("=", 1)
    key = key.strip()
    if not key or any(not part for part in key.split(".")):
        raise ConfigError("--set", key, "empty key path")
    try:
        value = yaml.safe_load(raw) if raw.strip() else ""
    except yaml.YAMLError as exc:
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise ConfigError("--set", key, f"value {raw!r} is not valid YAML ({problem})") from None
    return key.split("."), value


def apply_overrides(data: dict, overrides: Sequence[str]) -> dict:
    """Apply ``--set`` overrides to a raw config mapping (before typing).

    A numeric path part indexes a list: ``data.train.0.path=DIR`` sets the first training source's path;
    the index one past the end appends an item (``data.train.2.path=DIR`` adds a third source).
    """
    out = deep_merge({}, data)
    for text in overrides:
        path, value = parse_override(text)
        node = out
        for i, part in enumerate(path):
            last = i == len(path) - 1
            where = ".".join(path[: i + 1])
            if isinstance(node, list):
                if not part.lstrip("-").isdigit() or not -len(node) <= int(part) <= len(node):
                    raise ConfigError("--set", where, f"list index out of range (the list has {len(node)} items)")
                if int(part) == len(node):
                    node.append({})
                if last:
                    node[int(part)] = value
                    break
                node[int(part)] = nxt = _copy_container(node[int(part)])
            elif isinstance(node, dict):
                if last:
                    node[part] = value
                    break
                nxt = node.get(part)
                nxt = {} if nxt is None else _copy_container(nxt)
                node[part] = nxt
            else:
                raise ConfigError("--set", ".".join(path[:i]), "is not a section, cannot set a key inside it")
            if not isinstance(nxt, (dict, list)):
                raise ConfigError("--set", where, "is not a section, cannot set a key inside it")
            node = nxt
    return out


def _copy_container(x: Any) -> Any:
    if isinstance(x, dict):
        return dict(x)
    if isinstance(x, list):
        return list(x)
    return x


def load_config(path: str | os.PathLike, schema: type[T], overrides: Sequence[str] = ()) -> T:
    """Load a YAML config file (with inheritance and overrides) into the dataclass `schema`."""
    data = apply_overrides(load_yaml_with_inheritance(path), overrides)
    return from_dict(data, schema, source=str(path))


# --- typing -----------------------------------------------------------------------------------


def from_dict(data: Mapping, schema: type[T], source: str = "<config>", prefix: str = "") -> T:
    """Build dataclass `schema` from a mapping, checking keys, types and ranges recursively."""
    if not isinstance(data, Mapping):
        raise ConfigError(source, prefix, f"must be a mapping, got {type(data).__name__}")
    hints = get_type_hints(schema)
    fields = {f.name: f for f in dataclasses.fields(schema) if f.init}
    unknown = sorted(set(data) - set(fields))
    if unknown:
        key = _join(prefix, str(unknown[0]))
        raise ConfigError(source, key, f"unknown key (known: {', '.join(sorted(fields))})")
    kwargs = {}
    for name, f in fields.items():
        key = _join(prefix, name)
        if name not in data:
            if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
                raise ConfigError(source, key, "required key is missing")
            continue
        value = _coerce(data[name], hints[name], source, key)
        _check_range(value, f.metadata, source, key)
        kwargs[name] = value
    try:
        obj = schema(**kwargs)
        check = getattr(obj, "validate", None)
        if callable(check):
            check()
    except (TypeError, ValueError) as exc:
        # the constructor or validate() may name the field as "field: message"; report it at its dotted path
        name, sep, rest = str(exc).partition(": ")
        if sep and name in fields:
            raise ConfigError(source, _join(prefix, name), rest) from None
        raise ConfigError(source, prefix, str(exc)) from None
    return obj


def _join(prefix: str, name: str) -> str:
    return f"{prefix}.{name}" if prefix else name


def _type_name(tp: Any) -> str:
    return getattr(tp, "__name__", None) or str(tp).replace("typing.", "")


def _coerce(value: Any, tp: Any, source: str, key: str) -> Any:
    origin = get_origin(tp)
    if tp is Any:
        return value
    if origin in (Union, types.UnionType):
        args = get_args(tp)
        if value is None and type(None) in args:
            return None
        errors = []
        for arg in args:
            if arg is type(None):
                continue
            try:
                return _coerce(value, arg, source, key)
            except ConfigError as exc:
                errors.append(exc)
        raise ConfigError(source, key, f"expected {_type_name(tp)}, got {value!r}")
    if origin is Literal:
        choices = get_args(tp)
        if value not in choices:
            raise ConfigError(source, key, f"must be one of {list(choices)}, got {value!r}")
        return value
    if dataclasses.is_dataclass(tp):
        return from_dict(value if value is not None else {}, tp, source, key)
    if origin in (list, tuple, Sequence) or tp in (list, tuple):
        if not isinstance(value, (list, tuple)):
            raise ConfigError(source, key, f"expected a list, got {type(value).__name__} {value!r}")
        args = get_args(tp)
        if origin is tuple and args and args[-1] is not Ellipsis:
            if len(args) != len(value):
                raise ConfigError(source, key, f"expected {len(args)} items, got {len(value)}")
            items = [_coerce(v, a, source, f"{key}[{i}]") for i, (v, a) in enumerate(zip(value, args, strict=True))]
        else:
            item_tp = args[0] if args else Any
            items = [_coerce(v, item_tp, source, f"{key}[{i}]") for i, v in enumerate(value)]
        return tuple(items) if origin is tuple else items
    if origin in (dict, Mapping) or tp is dict:
        if not isinstance(value, Mapping):
            raise ConfigError(source, key, f"expected a mapping, got {type(value).__name__}")
        args = get_args(tp)
        vt = args[1] if len(args) == 2 else Any
        return {str(k): _coerce(v, vt, source, f"{key}.{k}") for k, v in value.items()}
    if tp is bool:
        if not isinstance(value, bool):
            raise ConfigError(source, key, f"expected true/false, got {value!r}")
        return value
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(source, key, f"expected an integer, got {value!r}")
        return value
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(source, key, f"expected a number, got {value!r}")
        return float(value)
    if tp is str:
        if not isinstance(value, str):
            raise ConfigError(source, key, f"expected a string, got {value!r}")
        return value
    if isinstance(tp, type) and isinstance(value, tp):
        return value
    raise ConfigError(source, key, f"expected {_type_name(tp)}, got {value!r}")


def _check_range(value: Any, meta: Mapping, source: str, key: str) -> None:
    if value is None:
        return
    items = value if isinstance(value, (list, tuple)) and meta.get("each", False) else [value]
    for v in items:
        if "min" in meta and v < meta["min"]:
            raise ConfigError(source, key, f"{v!r} is below the minimum {meta['min']}")
        if "max" in meta and v > meta["max"]:
            raise ConfigError(source, key, f"{v!r} is above the maximum {meta['max']}")
        if "choices" in meta and v not in meta["choices"]:
            raise ConfigError(source, key, f"must be one of {list(meta['choices'])}, got {v!r}")


def to_dict(obj: Any) -> Any:
    """A dataclass config -> plain YAML/JSON-able containers (the resolved config stored with outputs)."""
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {f.name: to_dict(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, (list, tuple)):
        return [to_dict(v) for v in obj]
    if isinstance(obj, dict):
        return {k: to_dict(v) for k, v in obj.items()}
    return obj


def dump_yaml(obj: Any) -> str:
    return yaml.safe_dump(to_dict(obj), sort_keys=False)


__all__ = [
    "ConfigError",
    "apply_overrides",
    "deep_merge",
    "dump_yaml",
    "from_dict",
    "load_config",
    "load_yaml_with_inheritance",
    "parse_override",
    "read_yaml",
    "to_dict",
]
