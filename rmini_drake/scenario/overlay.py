"""Command-line overrides (`--set KEY=VALUE`) laid over a scenario file as a YAML overlay.

The way Drake's `examples/hardware_sim/hardware_sim.py` does it: the file is loaded with
`yaml_load_typed(..., defaults=Scenario())`, then an overlay document is loaded with
`yaml_load_typed(data=overlay, defaults=<the file's result>)`, so the overlay names only
what it changes and everything else keeps the file's value.

Keys are dotted paths with list indices, as a user reads them in the file:
`planner.name`, `moving_obstacles[0].harmonic.frequency_hz`, `initial.joints[2]`.
Values are YAML scalars or flow lists (`0.06`, `RRTConnect`, `true`, `[1, 0, 0]`).
Drake's overlay replaces a list as a whole, so a key that goes through a list index puts
the whole current list (the file's, or the schema default) into the overlay with that
one element changed.

Every problem is a one-line `RminiUserError` naming the key: an unknown key (with the
keys allowed there), an index out of range, a value of the wrong type.
"""

from __future__ import annotations

import copy
import dataclasses
import re
import typing
from collections.abc import Iterable, Mapping
from pathlib import Path

import yaml
from pydrake.common.yaml import yaml_load_typed

from rmini_drake.errors import RminiUserError
from rmini_drake.scenario.typed_yaml import check_against_schema, load_typed_yaml, unwrap_optional

_TOKEN = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)((?:\[[^\]]*\])*)$")


def parse_assignment(text: str) -> tuple[str, object]:
    """'a.b[0]=VALUE' -> ('a.b[0]', parsed value); VALUE is read as YAML."""
    key, sep, value = text.partition("=")
    key = key.strip()
    if not sep or not key:
        raise RminiUserError(f"--set {text!r}: expected KEY=VALUE (e.g. planner.name=RRTConnect)")
    return key, parse_value(key, value)


def parse_value(key: str, text: str):
    try:
        return yaml.safe_load(text) if text.strip() else None
    except yaml.YAMLError:
        raise RminiUserError(f"--set {key}: {text!r} is not a YAML value") from None


def split_key(key: str) -> list[str | int]:
    """'moving_obstacles[0].harmonic.x' -> ['moving_obstacles', 0, 'harmonic', 'x']."""
    tokens: list[str | int] = []
    for part in key.split("."):
        match = _TOKEN.match(part)
        if not match:
            raise RminiUserError(f"--set {key}: {part!r} is not a field name (optionally with [index])")
        tokens.append(match.group(1))
        for index in re.findall(r"\[([^\]]*)\]", match.group(2)):
            if not index.isdigit():
                raise RminiUserError(f"--set {key}: bad list index [{index}] (a whole number >= 0)")
            tokens.append(int(index))
    return tokens


def _plain(value):
    """A loaded dataclass tree -> plain YAML data (what the file would say)."""
    if dataclasses.is_dataclass(value):
        return {f.name: _plain(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, list):
        return [_plain(v) for v in value]
    return value


def _coerce(annotation, value):
    # PyYAML reads "1e-3" as text (YAML 1.1 wants "1.0e-3"); a float field takes it as a number.
    annotation, _ = unwrap_optional(annotation)
    if annotation is float and isinstance(value, str):
        try:
            return float(value)
        except ValueError:
            return value
    return value


def build_overlay(base, overrides: Mapping[str, object]) -> dict:
    """The overlay document for `overrides` over the loaded dataclass tree `base`."""
    overlay: dict = {}
    for key, value in overrides.items():
        tokens = split_key(key)
        _set(overlay, type(base), _plain(base), tokens, value, key)
    return overlay


def _set(node: dict, schema, current: dict, tokens: list, value, key: str) -> None:
    """Writes value at tokens into the overlay mapping `node` of dataclass type `schema`."""
    name, rest = tokens[0], tokens[1:]
    hints = typing.get_type_hints(schema)
    if not isinstance(name, str) or name not in hints:
        raise RminiUserError(f"--set {key}: unknown key {name!r} (expected one of: {', '.join(sorted(hints))})")
    annotation, _ = unwrap_optional(hints[name])
    here = current.get(name) if isinstance(current, dict) else None
    if not rest:
        node[name] = _coerce(hints[name], value)
        return
    if typing.get_origin(annotation) is list:
        if name not in node:
            node[name] = copy.deepcopy(here) if isinstance(here, list) else []
        _set_in_list(node[name], annotation, tokens[1:], value, key, name)
        return
    if not dataclasses.is_dataclass(annotation):
        raise RminiUserError(f"--set {key}: {name!r} is a single value, it has no field {rest[0]!r}")
    child = node.setdefault(name, {})
    if not isinstance(child, dict):  # an earlier override set the whole mapping to a non-mapping
        raise RminiUserError(f"--set {key}: {name!r} was already set to {child!r}")
    _set(child, annotation, here if isinstance(here, dict) else {}, rest, value, key)


def _set_in_list(items: list, annotation, tokens: list, value, key: str, where: str) -> None:
    index, rest = tokens[0], tokens[1:]
    if not isinstance(index, int):
        raise RminiUserError(f"--set {key}: {where!r} is a list: give an index, e.g. {where}[0]")
    if index >= len(items):
        raise RminiUserError(f"--set {key}: index {index} is out of range ({where} has {len(items)} "
                             f"entr{'y' if len(items) == 1 else 'ies'})")
    (item_type,) = typing.get_args(annotation) or (typing.Any,)
    item_type, _ = unwrap_optional(item_type)
    if not rest:
        items[index] = _coerce(item_type, value)
    elif typing.get_origin(item_type) is list:
        if not isinstance(items[index], list):
            raise RminiUserError(f"--set {key}: {where}[{index}] is not a list")
        _set_in_list(items[index], item_type, rest, value, key, f"{where}[{index}]")
    elif dataclasses.is_dataclass(item_type):
        if items[index] is None:
            items[index] = {}
        _set(items[index], item_type, items[index], rest, value, key)
    else:
        raise RminiUserError(f"--set {key}: {where}[{index}] is a single value, it has no field {rest[0]!r}")


def apply_overlay(base, overrides: Mapping[str, object], source: str = "--set"):
    """`base` (a loaded dataclass tree) with `overrides` laid over it, checked against the schema."""
    if not overrides:
        return base
    schema = type(base)
    try:
        overlay = build_overlay(base, overrides)
        check_against_schema("", overlay, schema)
    except RminiUserError as error:
        text = str(error)
        raise RminiUserError(f"{source}: {text}" if text.startswith("--set") else f"{source}: --set {text}") from None
    try:
        return yaml_load_typed(schema=schema, data=yaml.safe_dump(overlay), defaults=base)
    except (RuntimeError, ValueError, TypeError, AssertionError) as exc:  # anything the walk missed
        raise RminiUserError(f"{source}: --set: {str(exc).splitlines()[0]}") from None


def load_with_overrides(path: Path | str, schema, overrides: Mapping[str, object] | None = None):
    """Reads `path` into `schema` (missing keys take defaults), then lays `overrides` over it."""
    base = load_typed_yaml(path, schema)
    return apply_overlay(base, overrides or {}, str(path))


def parse_assignments(texts: Iterable[str]) -> dict[str, object]:
    """['a=1', 'b.c=x'] -> {'a': 1, 'b.c': 'x'} (a later assignment of a key wins)."""
    result: dict[str, object] = {}
    for text in texts:
        key, value = parse_assignment(text)
        result[key] = value
    return result


def obstacle_phase_overrides(spec, phase: float) -> dict[str, float]:
    """Overrides putting every harmonic moving obstacle of the scenario `spec` at `phase` (rad)."""
    return {f"moving_obstacles[{i}].harmonic.phase_rad": float(phase)
            for i, obstacle in enumerate(spec.moving_obstacles) if obstacle.harmonic is not None}
