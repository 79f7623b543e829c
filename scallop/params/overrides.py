"""Dotted overrides (``fluid.n=0.2``) and the command line's values."""

from __future__ import annotations

import json
from collections.abc import Mapping
from typing import Any

from ..core.errors import ParameterError

#: The sections of a run, in order (``SECTIONS``).
SECTIONS = ("geometry", "fluid", "drive", "field", "initial", "solver")


def apply_overrides(tree: Mapping[str, Any], overrides: Mapping[str, Any]) -> dict[str, Any]:
    """Nested dict ``tree`` with dotted keys of ``overrides`` replaced (a new dict)."""
    out = {k: dict(v) if isinstance(v, Mapping) else v for k, v in tree.items()}
    for section in ("drive", "field"):  # a new kind starts from its own defaults
        new_kind = overrides.get(f"{section}.kind")
        if new_kind is not None and new_kind != out.get(section, {}).get("kind"):
            out[section] = {"kind": new_kind}
    for key, value in overrides.items():
        section, sep, name = key.partition(".")
        if not sep or not name or "." in name:
            raise ParameterError(key, value, "override keys are 'section.name', e.g. 'fluid.n'")
        if section not in SECTIONS:
            raise ParameterError(key, value, f"unknown section; known: {list(SECTIONS)}")
        out.setdefault(section, {})
        out[section][name] = value
    return out


def parse_value(text: str) -> Any:
    """A command-line value: an int, a float (``1e-14`` included), null (None: an optional
    key unset, ``fluid.wall_distance_m=null``), or the string itself."""
    if text == "null":
        return None
    for convert in (int, float):
        try:
            return convert(text)
        except ValueError:
            pass
    return text


def parse_assignment(text: str) -> tuple[str, Any]:
    """``'fluid.n=0.2'`` -> ``('fluid.n', 0.2)``; a value in brackets is a list of numbers
    (``'geometry.length_m=[1e-3, 2e-3, 1e-3]'``, nested for a matrix), read as JSON."""
    key, sep, value = text.partition("=")
    if not sep or not key.strip():
        raise ParameterError(text, text, "expected key=value, e.g. fluid.n=0.2")
    key, value = key.strip(), value.strip()
    if not value.startswith("["):
        return key, parse_value(value)
    try:
        listed = json.loads(value)
    except ValueError:
        listed = None
    if not _number_list(listed):
        raise ParameterError(key, value, "a list must be numbers in brackets, e.g. "
                             "[1e-3, 2e-3, 1e-3] (a matrix: [[1, 2], [3, 4]])")
    return key, listed


def _number_list(value: Any) -> bool:
    """A non-empty list of numbers, or of such lists."""
    if isinstance(value, list):
        return bool(value) and all(_number_list(v) for v in value)
    return isinstance(value, (int, float)) and not isinstance(value, bool)
