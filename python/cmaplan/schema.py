"""The machinery of the file formats: fields listed once drive reading, errors, defaults and writing.

A format is a frozen dataclass deriving from :class:`Schema` whose fields are made by
:func:`schema_field`: each field carries its parser (a :class:`Spec`), its default and a line of
documentation. That one list drives the keyword constructor (which parses and checks every value,
so that a document and Python code build the same objects), the error messages (unknown and missing
keys, what was expected and what was found, and where: the file and the key path), and writing
(:func:`to_document`), in the manner of Drake's YAML-loaded config structs::

    @dataclass(frozen=True)
    class Table(Schema, error=SceneError):
        size: tuple[float, float, float] = schema_field(Vector(3, LENGTH, " [m]"), doc="full extents [m]")
        pose: Pose = schema_field(Nested(Pose), doc="pose of the box's centre")

Specs raise :class:`SchemaError`; each format names the error class its documents raise
(``error=``), which the constructor turns every error of its fields into. Documents are YAML
(:func:`parse_document`) read strictly: duplicate keys are errors, ``1e-3`` is a number (YAML 1.2),
files larger than :data:`~cmaplan.limits.MAX_DOCUMENT_BYTES` are refused unread.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import os
import re
from collections.abc import Callable, Sequence
from dataclasses import field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from .limits import MAX_COORDINATE, MAX_DOCUMENT_BYTES, MAX_SIZE

__all__ = [
    "COORDINATE",
    "LENGTH",
    "NON_NEGATIVE",
    "POSITIVE",
    "Axis",
    "Flag",
    "Integer",
    "ListOf",
    "Names",
    "Nested",
    "Number",
    "Overrides",
    "Points",
    "Schema",
    "SchemaError",
    "Spec",
    "Text",
    "Vector",
    "Version",
    "Key",
    "cached_reader",
    "check_file",
    "check_json",
    "check_keys",
    "check_version",
    "describe",
    "dump_yaml",
    "field_names",
    "found",
    "json_defaults",
    "parse_document",
    "read_text",
    "schema_field",
    "schema_fields",
    "shipped_names",
    "shipped_path",
    "to_document",
    "yaml_document",
]


class SchemaError(ValueError):
    """A document that breaks its format: the message names the file and the place in it."""

    def __init__(self, message: str, path: Sequence[str | int] = (), source: str | None = None):
        self.message = message
        self.path = tuple(path)
        self.source = source
        super().__init__(self._text())

    def _text(self) -> str:
        location = ""
        for part in self.path:
            location += f"[{part}]" if isinstance(part, int) else (f".{part}" if location else part)
        return ": ".join(p for p in (self.source, location, self.message) if p)

    def within(self, part: str | int) -> SchemaError:
        """The same error one level further out: at ``part`` of the enclosing value."""
        return type(self)(self.message, (part, *self.path), self.source)

    def in_file(self, source: str) -> SchemaError:
        return type(self)(self.message, self.path, source)

    def as_kind(self, error: type[SchemaError]) -> SchemaError:
        """The same error as an ``error`` (a format's own class), unless it is one already."""
        return self if isinstance(self, error) else error(self.message, self.path, self.source)


# --------------------------------------------------------------------------------------------------
# Field parsers: each turns a document's value into the stored Python value and back.


def describe(value: Any) -> str:
    """What a document holds where something else was expected, for error messages."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return f"the boolean {value}"
    if isinstance(value, (int, float)):
        return f"the number {value!r}"
    if isinstance(value, str):
        return f"the string {value!r}"
    if isinstance(value, (list, tuple)):
        return f"a list of {len(value)} items"
    if isinstance(value, dict):
        return "a mapping"
    return f"a {type(value).__name__}"


class Spec:
    """How one field is read (``parse``: a document's value to the stored one, or a SchemaError) and
    written (``dump``)."""

    def parse(self, value: Any) -> Any:
        raise NotImplementedError

    def dump(self, value: Any) -> Any:
        return value


class Number(Spec):
    """A finite number, optionally bounded (``exclusive``: the minimum itself is refused)."""

    def __init__(self, minimum: float | None = None, exclusive: bool = False, maximum: float | None = None):
        self.minimum, self.exclusive, self.maximum = minimum, exclusive, maximum

    def expected(self) -> str:
        if self.minimum is None and self.maximum is None:
            return "a finite number"
        if self.maximum is None:
            return f"a number {'>' if self.exclusive else '>='} {self.minimum:g}"
        if self.minimum is None:
            return f"a number <= {self.maximum:g}"
        return f"a number in {'(' if self.exclusive else '['}{self.minimum:g}, {self.maximum:g}]"

    def parse(self, value: Any) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise SchemaError(f"expected {self.expected()}, got {describe(value)}")
        value = float(value)
        if not math.isfinite(value):
            raise SchemaError(f"expected {self.expected()}, got {value}")
        low = self.minimum is not None and (value <= self.minimum if self.exclusive else value < self.minimum)
        if low or (self.maximum is not None and value > self.maximum):
            raise SchemaError(f"expected {self.expected()}, got {value!r}")
        return value


POSITIVE = Number(0.0, exclusive=True)
NON_NEGATIVE = Number(0.0)
#: [m] a shape's extent (see cmaplan.limits.MAX_SIZE).
LENGTH = Number(0.0, exclusive=True, maximum=MAX_SIZE)
#: [m] a position's coordinate (see cmaplan.limits.MAX_COORDINATE).
COORDINATE = Number(-MAX_COORDINATE, maximum=MAX_COORDINATE)


class Integer(Spec):
    def __init__(self, minimum: int | None = None, maximum: int | None = None):
        self.minimum, self.maximum = minimum, maximum

    def parse(self, value: Any) -> int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise SchemaError(f"expected an integer, got {describe(value)}")
        if (self.minimum is not None and value < self.minimum) or (
            self.maximum is not None and value > self.maximum
        ):
            raise SchemaError(f"expected an integer in [{self.minimum}, {self.maximum}], got {value}")
        return value


class Version(Spec):
    """A format's version: ``current``, and the older versions still read (``also``); ``older`` maps
    versions no longer read to why."""

    def __init__(
        self, current: int, kind: str = "", older: dict[int, str] | None = None, also: tuple[int, ...] = ()
    ):
        self.current, self.kind, self.older, self.also = current, kind, dict(older or {}), tuple(also)

    def parse(self, value: Any) -> int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise SchemaError(f"expected the integer {self.current}, got {describe(value)}")
        if value != self.current and value not in self.also:
            reason = f": {self.older[value]}" if value in self.older else ""
            read = sorted({*self.also, self.current})
            if len(read) == 1:
                versions = f"version {read[0]}"
            else:
                versions = "versions " + ", ".join(map(str, read[:-1])) + f" and {read[-1]}"
            raise SchemaError(
                f"unsupported {self.kind + ' ' if self.kind else ''}version {value} "
                f"(this reader reads {versions}){reason}"
            )
        return value


class Flag(Spec):
    def parse(self, value: Any) -> bool:
        if not isinstance(value, bool):
            raise SchemaError(f"expected true or false, got {describe(value)}")
        return value


class Text(Spec):
    """A non-empty string, optionally one of ``choices``."""

    def __init__(self, choices: Sequence[str] | None = None):
        self.choices = tuple(choices) if choices else None

    def parse(self, value: Any) -> str:
        if not isinstance(value, str) or not value:
            raise SchemaError(f"expected a non-empty string, got {describe(value)}")
        if self.choices and value not in self.choices:
            raise SchemaError(f"expected one of: {', '.join(self.choices)}; got {value!r}")
        return value


def parse_items(spec: Spec, value: list | tuple) -> tuple:
    """Each item of a list parsed by ``spec``; an error names the item's index."""
    out = []
    for i, item in enumerate(value):
        try:
            out.append(spec.parse(item))
        except SchemaError as error:
            raise error.within(i) from None
    return tuple(out)


class Names(Spec):
    """A list of non-empty strings."""

    def parse(self, value: Any) -> tuple[str, ...]:
        if not isinstance(value, (list, tuple)):
            raise SchemaError(f"expected a list of names, got {describe(value)}")
        return parse_items(Text(), value)

    def dump(self, value: tuple) -> list:
        return list(value)


class Vector(Spec):
    """A list of ``size`` numbers (any number of them when None), each read by ``element``."""

    def __init__(self, size: int | None, element: Number | None = None, unit: str = ""):
        self.size, self.element, self.unit = size, element or Number(), unit

    def parse(self, value: Any) -> tuple[float, ...]:
        count = "numbers" if self.size is None else f"{self.size} numbers"
        if not isinstance(value, (list, tuple)):
            raise SchemaError(f"expected a list of {count}{self.unit}, got {describe(value)}")
        if self.size is not None and len(value) != self.size:
            raise SchemaError(f"expected a list of {count}{self.unit}, got {len(value)}")
        return parse_items(self.element, value)

    def dump(self, value: tuple[float, ...]) -> list:
        return list(value)


class Axis(Vector):
    """A non-zero 3-vector, stored normalised."""

    def __init__(self) -> None:
        super().__init__(3)

    def parse(self, value: Any) -> tuple[float, float, float]:
        v = np.asarray(super().parse(value))
        norm = float(np.linalg.norm(v))
        if norm < 1e-9:
            raise SchemaError("expected a non-zero axis, got [0, 0, 0]")
        return tuple(float(c) for c in v / norm)


class Points(Spec):
    """A non-empty list of 3D points [m]."""

    def parse(self, value: Any) -> tuple[tuple[float, float, float], ...]:
        if not isinstance(value, (list, tuple)) or not value:
            raise SchemaError(f"expected a non-empty list of [x, y, z] points [m], got {describe(value)}")
        return parse_items(Vector(3, unit=" [m]"), value)

    def dump(self, value: tuple) -> list:
        return [list(p) for p in value]


class Nested(Spec):
    """A mapping read as the Schema class ``cls`` (an instance of it is taken as it is)."""

    def __init__(self, cls: type):
        self.cls = cls

    def parse(self, value: Any) -> Any:
        if isinstance(value, self.cls):
            return value
        names = field_names(self.cls)
        if not isinstance(value, dict):
            raise SchemaError(f"expected a mapping with keys {', '.join(names)}; got {describe(value)}")
        for key in value:
            if key not in names:
                raise SchemaError(f"unknown key {key!r} (expected one of: {', '.join(names)})")
        return self.cls(**value)

    def dump(self, value: Any) -> dict:
        return to_document(value)


class ListOf(Spec):
    """A list of mappings read as ``cls``, at most ``maximum`` of them."""

    def __init__(self, cls: type, maximum: int | None = None):
        self.item, self.maximum = Nested(cls), maximum

    def parse(self, value: Any) -> tuple:
        if not isinstance(value, (list, tuple)):
            raise SchemaError(f"expected a list, got {describe(value)}")
        if self.maximum is not None and len(value) > self.maximum:
            raise SchemaError(f"expected at most {self.maximum} items, got {len(value)}")
        return parse_items(self.item, value)

    def dump(self, value: tuple) -> list:
        return [self.item.dump(v) for v in value]


class Overrides(Spec):
    """Fields of a C++ settings struct to override, as a sorted tuple of (name, value) pairs."""

    def __init__(self, settings: type, excluded: Sequence[str] = ()):
        self.settings, self.excluded = settings, tuple(excluded)

    def names(self) -> list:
        fields = [n for n in dir(self.settings) if not n.startswith("_")]
        return [n for n in fields if not callable(getattr(self.settings, n)) and n not in self.excluded]

    def parse(self, value: Any) -> tuple[tuple[str, float], ...]:
        if isinstance(value, tuple):
            value = dict(value)
        if not isinstance(value, dict):
            raise SchemaError(f"expected a mapping of {self.settings.__name__} fields, got {describe(value)}")
        names = self.names()
        out = {}
        for key, item in value.items():
            if key not in names:
                raise SchemaError(f"unknown key {key!r} (expected one of: {', '.join(names)})")
            try:
                out[key] = Number().parse(item)
            except SchemaError as error:
                raise error.within(key) from None
        return tuple(sorted(out.items()))

    def dump(self, value: tuple[tuple[str, float], ...]) -> dict:
        return dict(value)


# --------------------------------------------------------------------------------------------------
# Schema classes: fields carry their spec; the constructor parses and checks.


class _Required:
    def __repr__(self) -> str:
        return "<required>"


REQUIRED: Any = _Required()


def schema_field(spec: Spec, default: Any = REQUIRED, doc: str = "") -> Any:
    """A field of a :class:`Schema` class, read by ``spec``; required when it has no default."""
    return field(default=default, metadata={"spec": spec, "doc": doc})


def schema_fields(cls: type) -> list:
    """The fields a document of ``cls`` holds (those made by :func:`schema_field`), in order."""
    return [f for f in dataclasses.fields(cls) if "spec" in f.metadata]


def field_names(cls: type) -> list:
    return [f.name for f in schema_fields(cls)]


class Schema:
    """A format's record. The constructor parses every field through its spec (so that lists become
    tuples and mappings records), then runs the class's cross-field checks (``_check``); any error
    becomes the class's ``error``. ``flow=True`` writes it on one line (poses)."""

    _error: type[SchemaError] = SchemaError
    _flow: bool = False

    def __init_subclass__(cls, error: type[SchemaError] | None = None, flow: bool = False, **kwargs):
        super().__init_subclass__(**kwargs)
        if error is not None:
            cls._error = error
        cls._flow = flow

    def __post_init__(self) -> None:
        try:
            for f in schema_fields(type(self)):
                value = getattr(self, f.name)
                if value is REQUIRED:
                    raise SchemaError(f"missing required key {f.name!r}")
                if value is None and f.default is None:
                    continue
                try:
                    object.__setattr__(self, f.name, f.metadata["spec"].parse(value))
                except SchemaError as error:
                    raise error.within(f.name) from None
            self._check()
        except SchemaError as error:
            raise error.as_kind(self._error) from None

    def _check(self) -> None:
        pass


def to_document(obj: Any) -> dict:
    """A Schema record as plain YAML- and JSON-ready data (fields at None or an empty default left out)."""
    out = {}
    for f in schema_fields(type(obj)):
        value = getattr(obj, f.name)
        if value is None or (value == () and f.default == ()):
            continue
        out[f.name] = f.metadata["spec"].dump(value)
    return _FlowMap(out) if getattr(obj, "_flow", False) else out


# --------------------------------------------------------------------------------------------------
# YAML reading and writing.


class _FlowMap(dict):
    """A mapping written on one line (poses)."""


class _Dumper(yaml.SafeDumper):
    pass


_Dumper.add_representer(
    list,
    lambda d, v: d.represent_sequence(
        "tag:yaml.org,2002:seq", v, flow_style=not any(isinstance(item, (dict, list)) for item in v)
    ),
)
_Dumper.add_representer(
    _FlowMap, lambda d, v: d.represent_mapping("tag:yaml.org,2002:map", list(v.items()), flow_style=True)
)


def dump_yaml(document: dict, header: str) -> str:
    """YAML text of a document: ``header`` as a comment line, lists of numbers and poses on one line."""
    body = yaml.dump(
        document, Dumper=_Dumper, sort_keys=False, default_flow_style=False, allow_unicode=True, width=110
    )
    return f"# {header}\n{body}"


class _Loader(yaml.SafeLoader):
    """SafeLoader that rejects duplicate keys and reads 1e-3 and 2.5e3 as numbers (YAML 1.2), where
    PyYAML's YAML 1.1 rules would read them as strings."""

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict:
        seen = {}
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=deep)
            try:
                first = seen.get(key)
            except TypeError:
                raise SchemaError(
                    f"line {key_node.start_mark.line + 1}: expected a string key, got {describe(key)}"
                ) from None
            if first is not None:
                raise SchemaError(
                    f"line {key_node.start_mark.line + 1}: duplicate key {key!r} (first at line {first})"
                )
            seen[key] = key_node.start_mark.line + 1
        return super().construct_mapping(node, deep=deep)


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"),
)


def yaml_document(text: str, source: str) -> Any:
    """The YAML document of ``text``; a SchemaError naming ``source`` (and the line) if it is none."""
    try:
        return yaml.load(text, Loader=_Loader)  # noqa: S506 (a SafeLoader subclass)
    except SchemaError as error:
        raise error.in_file(source) from None
    except yaml.MarkedYAMLError as error:
        mark = error.problem_mark or error.context_mark
        where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark else ""
        raise SchemaError(
            f"{where}YAML syntax error: {error.problem or error.context}", source=source
        ) from None
    except yaml.YAMLError as error:
        raise SchemaError(f"YAML error: {error}", source=source) from None
    except RecursionError:
        raise SchemaError(
            "expected a YAML document, got one nested too deeply to read", source=source
        ) from None


def check_top_level(document: Any, cls: type, version: Spec) -> None:
    """A document of ``cls``: a mapping of its keys, its version (read first: it decides how to read
    the rest) supported."""
    names = field_names(cls)
    if document is None:
        raise SchemaError(f"expected a mapping with keys {', '.join(names)}; got an empty document")
    if not isinstance(document, dict):
        raise SchemaError(f"expected a mapping with keys {', '.join(names)}; got {describe(document)}")
    if "version" not in document:
        raise SchemaError("missing required key 'version'")
    try:
        version.parse(document["version"])
    except SchemaError as error:
        raise error.within("version") from None
    for key in document:
        if key not in names:
            raise SchemaError(f"unknown key {key!r} (expected one of: {', '.join(names)})")


def parse_document(text: str, source: str, cls: type, /, **extra: Any) -> Any:
    """A ``cls`` record from YAML text: the document checked at the top level (its ``version`` field
    first), then ``cls(**document, **extra)``. Errors are ``cls``'s error class and name ``source``."""
    version = next(f for f in schema_fields(cls) if f.name == "version").metadata["spec"]
    try:
        document = yaml_document(text, source)
        check_top_level(document, cls, version)
        return cls(**document, **extra)
    except SchemaError as error:
        raise error.as_kind(cls._error).in_file(error.source or source) from None


# --------------------------------------------------------------------------------------------------
# Files.


def check_file(path: Path, kind: str, error: type[SchemaError]) -> None:
    """FileNotFoundError when ``path`` does not exist, ``error`` when it is no regular file (a directory,
    a device such as /dev/zero, a pipe) or larger than MAX_DOCUMENT_BYTES."""
    if not path.exists():
        raise FileNotFoundError(f"{kind} file not found: {path}")
    if path.is_dir():
        raise error(f"expected a {kind} file, got a directory", source=str(path))
    if not path.is_file():
        raise error(
            f"expected a {kind} file, got a special file (a device, a pipe or a socket)", source=str(path)
        )
    size = path.stat().st_size
    if size > MAX_DOCUMENT_BYTES:
        raise error(
            f"expected a {kind} file of at most {MAX_DOCUMENT_BYTES} bytes, got {size}", source=str(path)
        )


def read_text(path: Path, source: str, error: type[SchemaError]) -> str:
    try:
        return path.read_text(encoding="utf-8")
    except UnicodeDecodeError as decode:
        raise error(f"expected UTF-8 text: {decode}", source=source) from None


def cached_reader(kind: str, error: type[SchemaError], parse: Callable, size: int = 32) -> Callable:
    """A reader of ``kind`` files: ``parse(text, shown_name, folder)`` once per path and modification
    time; a missing file is a FileNotFoundError, a directory or non-UTF-8 text an ``error``."""

    @functools.lru_cache(maxsize=size)
    def cached(resolved: str, mtime_ns: int, shown: str):
        return parse(read_text(Path(resolved), shown, error), shown, Path(resolved).parent)

    def read(path: str | os.PathLike):
        path = Path(path)
        check_file(path, kind, error)
        resolved = path.resolve()
        return cached(str(resolved), resolved.stat().st_mtime_ns, str(path))

    return read


def shipped_names(folder: str) -> list:
    """Names of the YAML files shipped in a package folder (``scenes``, ``tasks``)."""
    files = resources.files(__package__) / folder
    return sorted(p.name[: -len(".yaml")] for p in files.iterdir() if p.name.endswith(".yaml"))


def shipped_path(folder: str, name: str, kind: str) -> str:
    path = resources.files(__package__) / folder / f"{name}.yaml"
    if not path.is_file():
        known = ", ".join(shipped_names(folder))
        raise ValueError(f"unknown shipped {kind} {name!r}; expected one of: {known}")
    return str(path)


# --------------------------------------------------------------------------------------------------
# JSON records (plan files, run records): keys listed once drive checking and defaults. Their
# messages name the key and show what was found as JSON, e.g.
# ``key 'seed': expected an integer, found str "0"``.

_KINDS = {
    "number": ("a number", lambda v: _is_integer(v) or (isinstance(v, float) and math.isfinite(v))),
    "integer": ("an integer", lambda v: _is_integer(v)),
    "string": ("a string", lambda v: isinstance(v, str)),
    "boolean": ("a boolean", lambda v: isinstance(v, bool)),
    "object": ("an object", lambda v: isinstance(v, dict)),
    "list": ("a list", lambda v: isinstance(v, list)),
    "strings": ("a list of strings", lambda v: isinstance(v, list) and all(isinstance(s, str) for s in v)),
    "string map": (
        "an object of strings",
        lambda v: isinstance(v, dict) and all(isinstance(s, str) for s in v.values()),
    ),
}


def _is_integer(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def found(value: Any) -> str:
    """A JSON value as error messages show it: its Python type and its JSON text (shortened)."""
    import json

    text = json.dumps(value)
    kind = "null" if value is None else type(value).__name__
    return f"{kind} {text if len(text) <= 40 else text[:37] + '...'}"


@dataclasses.dataclass(frozen=True)
class Key:
    """One key of a JSON record: its ``kind`` (``number``, ``integer``, ``string``, ``boolean``,
    ``object``, ``list``, ``strings``: a list of strings, ``string map``: an object of strings),
    whether it may be null, the value it must have (``constant``) or be one of (``choices``), its
    bounds (``minimum``, ``maximum``), and its ``default`` in a new record. ``expected`` replaces the
    message's description of the kind."""

    name: str
    kind: str
    nullable: bool = False
    non_empty: bool = False
    minimum: float | None = None
    maximum: float | None = None
    choices: tuple[str, ...] | None = None
    constant: Any = None
    default: Any = REQUIRED
    expected: str | None = None

    def check(self, value: Any, error: Callable[[str], Exception], prefix: str = "") -> None:
        """Raise ``error`` unless ``value`` is a valid value of this key."""
        key = f"key '{prefix}{self.name}'"
        if value is None and self.nullable:
            return
        described, valid = _KINDS[self.kind]
        if self.expected is not None:
            described = self.expected
        if not valid(value):
            raise error(
                f"{key}: expected {described}{' or null' if self.nullable else ''}, found {found(value)}"
            )
        if self.constant is not None and value != self.constant:
            raise error(f"{key}: expected {self.constant!r}, found {value!r}")
        if self.non_empty and value == "":
            null = " or null" if self.nullable else ""
            raise error(f"{key}: expected a non-empty string{null}, found an empty string")
        if self.choices is not None and value not in self.choices:
            raise error(f"{key}: expected one of {', '.join(self.choices)}, found {value!r}")
        too_low = self.minimum is not None and value < self.minimum
        if too_low or (self.maximum is not None and value > self.maximum):
            if self.expected is not None:
                raise error(f"{key}: expected {described}, found {value!r}")
            raise error(f"{key}: expected a value >= {self.minimum:g}, found {value!r}")


def check_keys(
    record: dict, keys: Sequence[Key], error: Callable[[str], Exception], prefix: str = ""
) -> None:
    """Every key of ``keys`` present in ``record`` and no other."""
    names = [k.name for k in keys]
    for name in names:
        if name not in record:
            raise error(f"missing key '{prefix}{name}'")
    for name in record:
        if name not in names:
            raise error(f"unknown key '{prefix}{name}' (expected one of: {', '.join(names)})")


def check_json(
    record: Any, keys: Sequence[Key], error: Callable[[str], Exception], prefix: str = "", strict: bool = True
) -> None:
    """A JSON object holding ``keys`` (exactly them when ``strict``; otherwise more are ignored), each
    valid (see :meth:`Key.check`)."""
    if not isinstance(record, dict):
        where = f"key '{prefix[:-1]}': " if prefix else ""
        raise error(f"{where}expected a JSON object, found {found(record)}")
    if strict:
        check_keys(record, keys, error, prefix)
    else:
        for key in keys:
            if key.name not in record:
                raise error(f"missing key '{prefix}{key.name}'")
    for key in keys:
        key.check(record[key.name], error, prefix)


def check_version(
    value: Any, read: Sequence[int], error: Callable[[str], Exception], typed: bool = True
) -> None:
    """A record's ``version``: one of ``read`` (listed in messages in that order); ``typed``: a value
    that is no integer is named as such first."""
    if typed and not _is_integer(value):
        raise error(f"key 'version': expected an integer, found {found(value)}")
    if not _is_integer(value) or value not in read:
        raise error(f"key 'version': expected {' or '.join(map(str, read))}, found {value!r}")


def numeric_array(
    value: Any,
    key: str,
    error: Callable[[str], Exception],
    shape: tuple[int | None, ...],
    empty_ok: bool = False,
) -> np.ndarray:
    """A JSON key's (nested) list of numbers as a float array of ``shape`` (None: any length), every
    number finite; ``empty_ok``: an empty list stands for no rows of that shape. Raises ``error`` with
    what was expected and what was found (strings, booleans, nulls, ragged rows, another shape)."""
    try:
        array = np.asarray(value)
    except ValueError:  # rows of different lengths
        found = "rows of different lengths"
        raise error(f"key '{key}': expected numbers in rows of equal length, found {found}") from None
    if empty_ok and array.size == 0:
        return np.zeros([0 if n is None else n for n in shape])
    if array.dtype.kind not in "iuf":
        kinds = {"U": "strings", "b": "booleans", "O": "nulls, objects or mixed values"}
        raise error(f"key '{key}': expected numbers, found {kinds.get(array.dtype.kind, 'others')}")
    wanted = " x ".join("n" if n is None else str(n) for n in shape)
    if array.ndim != len(shape) or any(n is not None and n != m for n, m in zip(shape, array.shape)):
        raise error(f"key '{key}': expected an array of shape {wanted}, found shape {array.shape}")
    array = array.astype(float)
    if not np.all(np.isfinite(array)):
        raise error(f"key '{key}': expected finite numbers, found NaN or infinity")
    return array


def json_defaults(keys: Sequence[Key]) -> dict:
    """A new record: each key at its default (a copy of mutable ones)."""
    import copy

    return {k.name: copy.copy(k.default) for k in keys if k.default is not REQUIRED}
