"""Loading a dataclass tree from YAML with errors that name the file, the key and the problem.

Drake's `yaml_load_typed` does the conversion (Drake's convention for scenarios), but
its messages do not say where in the tree a problem is ("The fields ['x'] were unknown
to the schema"). So the raw YAML is first walked against the dataclass schema here:
unknown or misspelt keys, wrong types, NaN and infinities are reported as
`file: planner.time_limit_s: <problem>`, one line, before Drake sees the data.
"""

from __future__ import annotations

import dataclasses
import math
import types
import typing
from pathlib import Path

import yaml
from pydrake.common.yaml import yaml_load_typed

from rmini_drake.errors import RminiUserError, located


def _unwrap_optional(annotation):
    origin = typing.get_origin(annotation)
    if origin in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(annotation) if a is not type(None)]
        if len(args) == 1:
            return args[0], True
    return annotation, False


def _check(source: str, key: str, value, annotation) -> None:
    annotation, optional = _unwrap_optional(annotation)
    if value is None:
        if optional:
            return
        raise located(source, key, "a value is required here (got an empty value)")
    origin = typing.get_origin(annotation)
    if dataclasses.is_dataclass(annotation):
        if not isinstance(value, dict):
            raise located(source, key, f"expected a mapping of {annotation.__name__} fields, got {value!r}")
        hints = typing.get_type_hints(annotation)
        for name, item in value.items():
            child = f"{key}.{name}" if key else str(name)
            if name not in hints:
                raise located(source, child, f"unknown key (expected one of: {', '.join(sorted(hints))})")
            _check(source, child, item, hints[name])
        return
    if origin is list:
        if not isinstance(value, list):
            raise located(source, key, f"expected a list, got {value!r}")
        (item_type,) = typing.get_args(annotation) or (typing.Any,)
        for i, item in enumerate(value):
            _check(source, f"{key}[{i}]", item, item_type)
        return
    if annotation is bool:
        if not isinstance(value, bool):
            raise located(source, key, f"expected true or false, got {value!r}")
    elif annotation is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise located(source, key, f"expected a whole number, got {value!r}")
    elif annotation is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise located(source, key, f"expected a number, got {value!r}")
        if not math.isfinite(value):
            raise located(source, key, f"must be finite, got {value!r}")
    elif annotation is str:
        if not isinstance(value, str):
            raise located(source, key, f"expected text, got {value!r}")


def load_typed_yaml(path: Path | str, schema):
    """Reads `path` into an instance of the dataclass `schema` (defaults fill missing keys)."""
    path = Path(path)
    source = str(path)
    if not path.is_file():
        raise located(source, "", "file not found")
    text = path.read_text()
    try:
        raw = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark is not None else ""
        raise located(source, "", f"not valid YAML{where}") from None
    if raw is None:
        raw = {}
    _check(source, "", raw, schema)
    try:
        return yaml_load_typed(schema=schema, data=text if raw else "{}", defaults=schema())
    except (RuntimeError, ValueError, TypeError, AssertionError) as exc:  # anything the walk missed
        raise RminiUserError(f"{source}: {str(exc).splitlines()[0]}") from None


unwrap_optional = _unwrap_optional


def check_against_schema(source: str, raw, schema) -> None:
    """Walks raw YAML data against the dataclass `schema`; the first problem is a located error."""
    _check(source, "", raw, schema)
