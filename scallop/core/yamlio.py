"""The one way scallop reads YAML: strict about keys, YAML 1.2 about scalars, bounded.

PyYAML implements YAML 1.1, which reads ``1e-3`` and ``1E5`` (no dot) as strings and lets a
repeated key silently replace the first. Here a float is any YAML 1.2 float (``1e-3``,
``2.5E-14``, ``.5``, ``-inf``), an integer is decimal digits (``8``; ``010`` is ten), a boolean
is ``true`` or ``false``, and a key repeated in one mapping, a syntax error or bytes that are
not UTF-8 raise a ``ParameterError`` naming the source, the line and the column.

Snakemake reads the workflow's config with YAML 1.1 and cannot be told otherwise, so a plain
scalar that YAML 1.1 reads as a number, a boolean or a date and YAML 1.2 reads as something
else (``4_0``, 40 to YAML 1.1; ``010``, 8; ``1:30``, 90; ``yes``, true; ``0x10``, 16) is an error
naming its key: it would mean one thing to Snakemake and another here.

Every source is bounded before it can cost time or memory: at most ``MAX_BYTES`` read (an
endless ``/dev/zero`` stops there), ``MAX_DEPTH`` levels of nesting, ``MAX_NODES`` values once
aliases are expanded (a billion-laughs file is refused while it is being read, before any
value is built; docs/inputs.md has the measured time and memory).
"""

from __future__ import annotations

import os
import re
from pathlib import Path
from typing import Any

import yaml

from .errors import ParameterError, shown

#: Bytes read from a YAML source at most: the workflow's config is 8 kB, its schema 23 kB.
MAX_BYTES = 1 << 20
#: Levels of nesting at most (the schema has 9); deeper is refused before Python's recursion
#: limit (about 1,000 levels) would end the read with a traceback.
MAX_DEPTH = 32
#: Values (scalars, lists, mappings) at most with every alias expanded: the schema has about
#: 2,000, a sweep of 10,000 listed points 10,000. Every consumer (the schema's validation,
#: the coercion of strings, the hash of a point) walks the expanded tree.
MAX_NODES = 100_000

#: YAML 1.2 core-schema floats: digits with an optional dot and exponent, or inf / nan.
_FLOAT_12 = re.compile(
    r"""^(?:[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?
        |[-+]?\.(?:inf|Inf|INF)
        |\.(?:nan|NaN|NAN))$""",
    re.VERBOSE,
)
#: YAML 1.2 core-schema integers (decimal; the 0o and 0x forms are left out: YAML 1.1 reads
#: 0x10 as 16 too, but 0o17 as text) and booleans.
_INT_12 = re.compile(r"^[-+]?[0-9]+$")
_BOOL_12 = re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$")
_TAG = "tag:yaml.org,2002:"
#: The YAML 1.1 types whose reading YAML 1.2 must agree with.
_TYPED_11 = {f"{_TAG}{kind}" for kind in ("int", "float", "bool", "timestamp")}


def _resolve(loader: type, value: str) -> str:
    """The tag ``loader``'s implicit resolvers give a plain scalar (``yaml.SafeLoader``: YAML
    1.1, Snakemake's reading)."""
    resolvers = loader.yaml_implicit_resolvers
    for tag, regexp in resolvers.get(value[:1], []) + resolvers.get(None, []):
        if regexp.match(value):
            return tag
    return f"{_TAG}str"


class LimitError(yaml.MarkedYAMLError):
    """A YAML source beyond a limit, or read differently by YAML 1.1 and 1.2."""


#: libyaml's parser and composer when PyYAML has them (8 times faster than PyYAML's own:
#: 100,000 values in 0.3 s instead of 2.5 s); the constructor, the resolvers and the checks
#: are PyYAML's Python either way.
_BASE = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


class _Frame:
    """An open sequence or mapping of the event pass."""

    __slots__ = ("label", "mapping", "items", "key", "values", "anchor")

    def __init__(self, label: str, mapping: bool, anchor: str | None):
        self.label, self.mapping, self.anchor = label, mapping, anchor
        self.items, self.key, self.values = 0, "?", 0


def check_events(text: str) -> None:
    """Raise a LimitError at the first event beyond a limit (MAX_DEPTH, MAX_NODES with aliases
    expanded, an alias to a value that contains it) or at a plain scalar YAML 1.1 reads
    otherwise; syntax errors are PyYAML's. One pass over the parser's events, nothing built:
    time and memory grow with the text, never with what its aliases expand to."""
    frames: list[_Frame] = []
    sizes: dict[str, int] = {}  # anchor -> the values of its node, aliases expanded
    total = 0

    def add(values: int, mark) -> None:
        nonlocal total
        total += values
        if total > MAX_NODES:
            raise LimitError(None, None, f"more than {MAX_NODES} values once aliases are "
                             "expanded (an alias bomb?)", mark)
        if frames:
            frames[-1].values += values

    def label() -> str:
        if not frames:
            return ""
        parent = frames[-1]
        if parent.mapping:
            return "?" if parent.items % 2 == 0 else parent.key
        return str(parent.items)

    def placed(event) -> None:  # a node is complete in its parent
        if frames:
            parent = frames[-1]
            if parent.mapping and parent.items % 2 == 0:
                parent.key = event.value if isinstance(event, yaml.ScalarEvent) else "?"
            parent.items += 1

    for event in yaml.parse(text, Loader=_BASE):
        mark = event.start_mark
        if isinstance(event, yaml.ScalarEvent):
            if event.tag is None and event.implicit[0] and not event.style:  # plain
                where, here = ".".join(f.label for f in frames if f.label), label()
                path = ".".join(p for p in (where, here) if p and p != "?")
                if here == "?":  # a key
                    name = f"a key of {where}" if where else "a key"
                else:
                    name = f"{path or 'the document'} ="
                _check_plain(event, name)
            if event.anchor is not None:
                sizes[event.anchor] = 1
            add(1, mark)
            placed(event)
        elif isinstance(event, yaml.AliasEvent):
            if event.anchor not in sizes:
                inside = any(f.anchor == event.anchor for f in frames)
                raise LimitError(None, None, f"alias *{event.anchor} "
                                 + ("refers to a value that contains it" if inside
                                    else "names no anchor before it"), mark)
            add(sizes[event.anchor], mark)
            placed(event)
        elif isinstance(event, yaml.CollectionStartEvent):
            if len(frames) >= MAX_DEPTH:
                raise LimitError(None, None, f"nested deeper than {MAX_DEPTH} levels", mark)
            frames.append(_Frame(label(), isinstance(event, yaml.MappingStartEvent),
                                 event.anchor))
        elif isinstance(event, yaml.CollectionEndEvent):
            frame = frames.pop()
            add(1, mark)
            if frame.anchor is not None:
                sizes[frame.anchor] = frame.values + 1
            placed(event)


def _check_plain(event, where: str) -> None:
    """A plain scalar that YAML 1.1 (Snakemake) types as a number, a boolean or a date must
    read the same in YAML 1.2; ``where`` names it in the message ('base.n =', 'the key')."""
    value = event.value
    tag_11 = _resolve(yaml.SafeLoader, value)
    if tag_11 not in _TYPED_11:
        return
    tag_12 = _resolve(StrictLoader, value)
    leading_zero = (tag_11 == f"{_TAG}int"  # 010: 8 to YAML 1.1, 10 to YAML 1.2
                    and re.match(r"^[-+]?0[0-9]", value) is not None)
    if tag_11 == tag_12 and not leading_zero:
        return
    read_11 = yaml.load(value, Loader=yaml.SafeLoader)
    read_12 = yaml.load(value, Loader=StrictLoader)
    raise LimitError(
        None, None, f"{where} {shown(value)}: is {shown(read_11)} to YAML "
        f"1.1 (Snakemake) but {shown(read_12)} to YAML 1.2; write it so both agree (40, not "
        "4_0 or 040; true, not yes; quoted if it is text)", event.start_mark)


class StrictLoader(_BASE):
    """A safe loader with YAML 1.2 scalars that rejects a key repeated in one mapping (the
    limits and the YAML 1.1 readings are ``check_events``'s, run first)."""

    def construct_mapping(self, node, deep=False):
        if isinstance(node, yaml.MappingNode):
            seen: dict[Any, Any] = {}
            for key_node, _ in node.value:
                key = self.construct_object(key_node, deep=deep)
                try:
                    repeated = key in seen
                except TypeError:  # a list or a mapping as a key
                    raise yaml.constructor.ConstructorError(
                        "while reading a mapping", node.start_mark,
                        f"found a key that is a {type(key).__name__}, not a name",
                        key_node.start_mark) from None
                if repeated:
                    mark = key_node.start_mark
                    raise yaml.constructor.ConstructorError(
                        "while reading a mapping", node.start_mark,
                        f"found key {shown(key)} twice (first on line {seen[key].line + 1})",
                        mark)
                seen[key] = key_node.start_mark
        return super().construct_mapping(node, deep=deep)

    def construct_yaml_int(self, node):
        value = self.construct_scalar(node)
        try:
            return int(value, 10)
        except ValueError as err:  # beyond Python's 4,300 digits
            raise yaml.constructor.ConstructorError(
                None, None, f"{shown(value)} is not a usable integer ({err})",
                node.start_mark) from None


# Resolvers are per class and are looked up by first character: replace the YAML 1.1 float,
# int, bool and timestamp resolvers by the YAML 1.2 ones.
_DROPPED = {f"{_TAG}{kind}" for kind in ("float", "int", "bool", "timestamp")}
StrictLoader.yaml_implicit_resolvers = {
    first: [(tag, regexp) for tag, regexp in resolvers if tag not in _DROPPED]
    for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()
}
StrictLoader.add_implicit_resolver(f"{_TAG}bool", _BOOL_12, list("tTfF"))
StrictLoader.add_implicit_resolver(f"{_TAG}int", _INT_12, list("-+0123456789"))
StrictLoader.add_implicit_resolver(f"{_TAG}float", _FLOAT_12, list("-+.0123456789"))
StrictLoader.add_constructor(f"{_TAG}int", StrictLoader.construct_yaml_int)


class YamlError(ParameterError):
    """A YAML source that cannot be read: one line naming the source and, where there is
    one, the line and column."""

    def __init__(self, source: str, reason: str):
        ValueError.__init__(self, f"{source}: {reason}")
        self.name, self.value = source, None


def _where(err: yaml.YAMLError) -> str:
    mark = getattr(err, "problem_mark", None) or getattr(err, "context_mark", None)
    problem = getattr(err, "problem", None) or str(err).splitlines()[0]
    if mark is None:
        return problem
    return f"line {mark.line + 1}, column {mark.column + 1}: {problem}"


def load_yaml(source: str | os.PathLike, name: str | None = None) -> Any:
    """The data of a YAML file (a ``Path``) or of YAML text (a ``str``).

    ``name`` labels the source in errors (default: the path, or 'YAML'). Every error is a
    YamlError (a ParameterError) with one line: unreadable file, non-UTF-8 bytes, syntax error,
    repeated key, a scalar YAML 1.1 reads otherwise, or a limit passed (size, nesting,
    expanded values), with the line and column where there is one."""
    if isinstance(source, os.PathLike):
        path = Path(source)
        label = f"{name} {path}" if name else str(path)
        try:
            with open(path, "rb") as stream:  # never more than the limit: /dev/zero ends
                raw = stream.read(MAX_BYTES + 1)
        except OSError as err:
            raise YamlError(label, f"cannot be read ({err.strerror})") from None
        if len(raw) > MAX_BYTES:
            raise YamlError(label, f"is larger than {MAX_BYTES} bytes, the most a YAML file "
                            "may have here")
        try:
            text = raw.decode("utf-8")
        except UnicodeDecodeError as err:
            line = raw[: err.start].count(b"\n") + 1
            raise YamlError(label, f"is not UTF-8 text (byte {err.start} on line {line} is "
                            f"{raw[err.start:err.start + 1]!r})") from None
    else:
        text, label = str(source), name or "YAML"
        if len(text) > MAX_BYTES:
            raise YamlError(label, f"is longer than {MAX_BYTES} characters, the most YAML "
                            "may have here")
    try:
        check_events(text)
        return yaml.load(text, Loader=StrictLoader)  # StrictLoader is a safe loader
    except yaml.YAMLError as err:
        raise YamlError(label, f"invalid YAML at {_where(err)}") from None
