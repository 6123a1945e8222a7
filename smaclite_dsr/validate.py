"""Validation of YAML data into typed values, with errors that name the file, the field and what was expected.

Every YAML file of the package (scenarios, unit tables, trainers, experiments) is read through
`Fields`, so a mistake always reads the same way:

    scenarios/my_map.yaml: field 'allies[0].count': expected a positive integer, got -2
"""
from __future__ import annotations

import copy
import functools
import math
import os
import re
import stat
from pathlib import Path
from typing import Any, Callable, Iterable

import yaml


class ConfigError(ValueError):
    """A YAML file (or an override of one) is malformed; the message says where and why. `field` is the
    dotted name of the offending field when one is to blame (for errors that re-attribute a layer)."""

    def __init__(self, message: str, field: str | None = None):
        super().__init__(message)
        self.field = field


def is_number(value: Any) -> bool:
    """A finite int or float, not a bool (an int too large for a float is not finite)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return False
    try:
        return math.isfinite(value)
    except OverflowError:
        return False


_REQUIRED = object()


MAX_YAML_BYTES = 1 << 20
"""Largest YAML file read (1 MiB): the package's largest file is 5 KB."""
MAX_YAML_DEPTH = 64
"""Deepest nesting of mappings and sequences, aliases expanded (the package's files nest 5 deep)."""
MAX_YAML_NODES = 20_000
"""Most nodes (scalars, mappings, sequences) a YAML document may hold once every alias is expanded,
each reference counted in full (the package's largest file has 190): bounds what anything that walks
the data (validation, a copy, an error message) can cost, so an alias bomb is refused before any
expansion. Composing and constructing 20,000 nodes takes about 0.3 s here."""

_BaseLoader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
"""libyaml's parser where PyYAML was built with it (about 10x faster), else the pure-Python one."""


_TAGS = "tag:yaml.org,2002:"
_MERGE = _TAGS + "merge"


class _UniqueKeyLoader(_BaseLoader):
    """PyYAML's safe loader, except that a key given twice in one mapping is an error (PyYAML keeps
    the last silently; YAML 1.2 requires keys to be unique). The merge key `<<` (YAML 1.1) works: the
    keys it brings in may be given again beside it, which is what merging is for. The node whose value
    could not be built is kept (`failed`), so an error can name its field and line."""

    failed = None
    expected: str | None = None
    """What the failed node should have been, where its tag does not say (a merge's value, a key)."""

    def _fail(self, node, expected: str, problem: str):
        self.failed, self.expected = node, expected
        raise yaml.constructor.ConstructorError(None, None, problem, node.start_mark)

    def construct_object(self, node, deep=False):
        try:
            return super().construct_object(node, deep=deep)
        except Exception:
            if self.failed is None:  # the innermost node: its parents re-raise through here too
                self.failed = node
            raise

    def construct_mapping(self, node, deep=False):
        if not isinstance(node, yaml.MappingNode):
            self._fail(node, EXPECTED.get(node.tag.removeprefix(_TAGS), "a mapping"), f"found a {node.id}")
        seen: dict[Any, Any] = {}
        for key_node, value_node in node.value:
            if key_node.tag == _MERGE:
                if _MERGE in seen:  # PyYAML would keep the last one's keys only
                    raise ConfigError(f"merge key '<<' given twice in one mapping, on line "
                                      f"{key_node.start_mark.line + 1} (first on line {seen[_MERGE].line + 1}); "
                                      "merge several with <<: [*a, *b]")
                seen[_MERGE] = key_node.start_mark
                merged = value_node.value if isinstance(value_node, yaml.SequenceNode) else [value_node]
                if not all(isinstance(m, yaml.MappingNode) for m in merged):
                    self._fail(value_node, EXPECTED["merge"], "a merge key's value is not a mapping")
                continue
            key = self.construct_object(key_node, deep=deep)
            try:
                hash(key)
            except TypeError:
                self._fail(key_node, "a key that is a scalar (text or a number), not a list or mapping",
                           f"found the key {key!r}")
            if key in seen:
                raise ConfigError(f"duplicate key {key!r} on line {key_node.start_mark.line + 1} (first given "
                                  f"on line {seen[key].line + 1})")
            seen[key] = key_node.start_mark
        return super().construct_mapping(node, deep=deep)


def _line(event: Any) -> str:
    mark = getattr(event, "start_mark", None)
    return f" line {mark.line + 1}" if mark is not None else " an unknown line"


def check_yaml_bounds(text: str) -> None:
    """Refuse YAML text over MAX_YAML_BYTES, nested deeper than MAX_YAML_DEPTH or holding more than
    MAX_YAML_NODES nodes once aliases are expanded, before anything is composed: one pass over the
    parser's events (no recursion, no node built), stopping at the first bound crossed. An anchored
    node's expanded size and height are recorded when it ends, so an alias costs what its node costs;
    an alias to a node still open (a recursive structure) is refused, as nothing can expand it."""
    try:
        size = len(text.encode("utf-8"))
    except UnicodeEncodeError as exc:  # e.g. a command-line argument of bytes that are not UTF-8
        raise ConfigError(f"not UTF-8 text (character {exc.start + 1} cannot be encoded)") from None
    if size > MAX_YAML_BYTES:
        raise ConfigError(f"{size:,} bytes, over the bound of {MAX_YAML_BYTES:,} bytes (1 MiB) for a YAML file")
    anchors: dict[str, tuple[int, int]] = {}
    """anchor -> (expanded node count, expanded height) of its node."""
    open_: list[list] = []
    """The collections being read: [anchor, node count so far, height of the tallest child]."""
    total = 0

    def add(count: int, height: int, event: Any) -> None:
        nonlocal total
        total += count
        if total > MAX_YAML_NODES:
            raise ConfigError(f"more than {MAX_YAML_NODES:,} YAML nodes once aliases are expanded (the bound), "
                              f"at{_line(event)}")
        if len(open_) + height > MAX_YAML_DEPTH:
            raise ConfigError(f"YAML nested deeper than {MAX_YAML_DEPTH} levels (the bound, aliases expanded), "
                              f"at{_line(event)}")
        if open_:
            open_[-1][1] += count
            open_[-1][2] = max(open_[-1][2], height)

    for event in yaml.parse(text, Loader=_BaseLoader):
        if isinstance(event, yaml.ScalarEvent):
            add(1, 0, event)
            if event.anchor is not None:
                anchors[event.anchor] = (1, 0)
        elif isinstance(event, yaml.AliasEvent):
            if event.anchor not in anchors:
                if any(node[0] == event.anchor for node in open_):
                    raise ConfigError(f"alias *{event.anchor} at{_line(event)} refers to a node that contains it "
                                      "(a recursive structure)")
                continue  # an undefined alias: composing the document reports it
            add(*anchors[event.anchor], event)
        elif isinstance(event, yaml.CollectionStartEvent):
            add(1, 1, event)
            open_.append([event.anchor, 1, 0])
        elif isinstance(event, yaml.CollectionEndEvent):
            anchor, count, height = open_.pop()
            if anchor is not None:
                anchors[anchor] = (count, height + 1)
            if open_:  # the collection's own node was counted when it started
                open_[-1][1] += count - 1
                open_[-1][2] = max(open_[-1][2], height + 1)


EXPECTED = {"map": "a mapping ({key: value, ...})", "seq": "a sequence ([a, b, ...])", "bool": "true or false",
            "int": "an integer (of at most 4,300 digits)", "float": "a number", "null": "null (or ~)",
            "timestamp": "a date (2001-12-14) or a timestamp (2001-12-14 21:59:43)", "binary": "base64 text",
            "set": "a set ({a, b}: a mapping without values)", "omap": "a sequence of one-key mappings",
            "pairs": "a sequence of one-key mappings", "str": "a scalar (text)", "merge": "a mapping or a list of "
            "mappings to merge (<<: *anchor)"}
"""What a value of each YAML tag must look like, for the errors of values YAML cannot build."""


def _find(root: Any, target: Any = None, mark: Any = None) -> tuple[str, Any] | None:
    """The dotted field name ('allies[0].count') of a composed node: `target` itself, or the node that
    starts at `mark`; without recursion (a tree may be 64 deep)."""
    stack = [(root, "")]
    while stack:
        node, where = stack.pop()
        if node is target or (mark is not None and node.start_mark.index == mark.index):
            return where, node
        if isinstance(node, yaml.MappingNode):
            for k, v in node.value:
                key = k.value if isinstance(k, yaml.ScalarNode) else f"<{k.id}>"
                stack.append((v, f"{where}.{key}" if where else str(key)))
                stack.append((k, f"{where}.{key}" if where else str(key)))
        elif isinstance(node, yaml.SequenceNode):
            stack += [(v, f"{where}[{i}]") for i, v in enumerate(node.value)]
    return None


def _construct_error(root: Any, loader: Any, exc: Exception) -> ConfigError:
    """A value YAML could not build, as 'field F (line L): expected E, got TEXT (cause)'."""
    mark = getattr(exc, "problem_mark", None)
    found = _find(root, target=loader.failed) if loader.failed is not None else None
    found = found or (_find(root, mark=mark) if mark is not None else None)
    cause = getattr(exc, "problem", None) or f"{type(exc).__name__}: {exc}"
    cause = " ".join(str(cause).split())[:160]
    tail = "" if loader.expected is not None else f" ({cause})"
    if found is None:
        line = f" (line {mark.line + 1})" if mark is not None else ""
        return ConfigError(f"a value YAML cannot build{line}: {cause}")
    where, node = found
    field = f"field '{where}'" if where else "the document"
    head = f"{field} (line {node.start_mark.line + 1})"
    tag = node.tag.removeprefix(_TAGS)
    if loader.expected is None and tag not in EXPECTED:
        return ConfigError(f"{head}: unknown tag {'!!' + tag if tag != node.tag else node.tag}; a YAML file here "
                           "takes YAML's own types (!!str, !!int, !!float, !!bool, !!null, !!map, !!seq, ...), never "
                           "a Python object", where or None)
    expected = loader.expected or f"!!{tag}: {EXPECTED[tag]}"
    if isinstance(node, yaml.ScalarNode):
        got = repr(node.value) if len(node.value) <= 50 else f"{node.value[:40]!r}... ({len(node.value):,} characters)"
    else:
        got = f"a {node.id}"
    return ConfigError(f"{head}: expected {expected}, got {got}{tail}", where or None)



_UniqueKeyLoader.add_implicit_resolver(  # YAML 1.2's floats without a dot (1e-3, 5E4): PyYAML's 1.1 rules read
    _TAGS + "float", re.compile(r"^[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)[eE][-+]?[0-9]+$"),  # them as strings
    list("-+0123456789."))

def parse_yaml(text: str) -> Any:
    """YAML text -> data, within the bounds of `check_yaml_bounds`, rejecting duplicate keys (errors
    are `yaml.YAMLError` or `ConfigError`; a value YAML cannot build names its field and line)."""
    check_yaml_bounds(text)
    loader = _UniqueKeyLoader(text)
    try:
        root = loader.get_single_node()  # composing: a syntax error is a YAMLError with its line
        if root is None:
            return None
        try:
            return loader.construct_document(root)
        except ConfigError:
            raise
        except Exception as exc:  # noqa: BLE001 - PyYAML's constructors on values they do not expect: an int
            # of 5,000 digits (Python refuses it), a date 2001-13-45, `!!bool maybe` (a KeyError inside PyYAML)
            raise _construct_error(root, loader, exc) from None
    finally:
        loader.dispose()


def file_kind(path: str | Path) -> str | None:
    """What `path` is when it exists but is not a regular file ('a folder', 'a FIFO (named pipe)', 'a
    character device', ...), or None (a regular file, a link to one, or nothing there)."""
    try:
        mode = os.stat(path).st_mode
    except (OSError, ValueError):
        return None
    for test, name in ((stat.S_ISDIR, "a folder"), (stat.S_ISFIFO, "a FIFO (named pipe)"),
                       (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
                       (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return name
    return None if stat.S_ISREG(mode) else "not a regular file"


def load_yaml(path: str | Path) -> dict:
    """Read a YAML mapping, turning parse errors, duplicate keys and bounds crossed into `ConfigError`s
    that name the file. Only a regular file is opened (a FIFO would block, /dev/zero never end), and no
    more than the bound is read, whatever its size claims."""
    path = Path(path)
    kind = file_kind(path)
    if kind is not None:
        raise ConfigError(f"{path}: {kind}, not a YAML file")
    try:
        size = path.stat().st_size
        if size > MAX_YAML_BYTES:  # refused before it is read
            raise ConfigError(f"{path}: {size:,} bytes, over the bound of {MAX_YAML_BYTES:,} bytes (1 MiB) "
                              "for a YAML file")
        with open(path, "rb") as fh:
            data = fh.read(MAX_YAML_BYTES + 1)
        if len(data) > MAX_YAML_BYTES:  # a file that grew, or one whose size the OS does not know
            raise ConfigError(f"{path}: over the bound of {MAX_YAML_BYTES:,} bytes (1 MiB) for a YAML file")
        text = data.decode("utf-8")
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read file ({exc.strerror})") from None
    except UnicodeDecodeError:
        raise ConfigError(f"{path}: not a text file (not UTF-8)") from None
    return copy.deepcopy(_parsed(str(path), text))


@functools.lru_cache(maxsize=256)
def _parsed(path: str, text: str) -> dict:
    """The mapping of one file's text, parsed once per text (a sweep's check reads the same scenario and
    trainer files for every cell: parsing is most of its time); `load_yaml` hands out copies."""
    try:
        data = parse_yaml(text)
    except ConfigError as exc:
        raise ConfigError(f"{path}: {exc}") from None
    except yaml.YAMLError as exc:
        raise ConfigError(f"{path}: not valid YAML: {exc}") from None
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: expected a mapping of fields at the top level, got {type(data).__name__}")
    return data


def describe(value: Any) -> str:
    if isinstance(value, int) and not isinstance(value, bool) and value.bit_length() > 64:
        return f"an integer of {value.bit_length()} bits (int)"
    text = repr(value)
    if isinstance(value, str) and len(text) > 80:
        return f"{text[:60]}... (str of {len(value)} characters)"
    if isinstance(value, (dict, list)):
        return text if len(text) <= 80 else f"a {type(value).__name__} of {len(value)} items"
    return f"{text} ({type(value).__name__})"


class Fields:
    """A cursor over one YAML mapping: typed reads, then `done()` rejects the keys nobody read."""

    def __init__(self, data: Any, source: str, path: str = ""):
        self.source = source
        self.path = path
        if not isinstance(data, dict):
            self.fail("", "a mapping of fields", data)
        self.data = data
        self._read: set[str] = set()

    def where(self, name: str) -> str:
        if not name:
            return self.path
        return f"{self.path}.{name}" if self.path else name

    def fail(self, name: str, expected: str, got: Any = _REQUIRED) -> None:
        field = self.where(name)
        head = f"{self.source}: field '{field}'" if field else f"{self.source}"
        if got is _REQUIRED:
            raise ConfigError(f"{head}: {expected}", field or None)
        raise ConfigError(f"{head}: expected {expected}, got {describe(got)}", field or None)

    def has(self, name: str) -> bool:
        return name in self.data

    def raw(self, name: str, default: Any = _REQUIRED) -> Any:
        self._read.add(name)
        if name not in self.data:
            if default is _REQUIRED:
                self.fail(name, "missing required field")
            return default
        return self.data[name]

    def sub(self, name: str, default: Any = _REQUIRED) -> "Fields":
        value = self.raw(name, default)
        return Fields(value, self.source, self.where(name))

    def items(self, name: str, default: Any = _REQUIRED) -> list["Fields"]:
        value = self.raw(name, default)
        if not isinstance(value, list):
            self.fail(name, "a list", value)
        return [Fields(v, self.source, f"{self.where(name)}[{i}]") for i, v in enumerate(value)]

    def str(self, name: str, default: Any = _REQUIRED, choices: Iterable[str] | None = None) -> str:
        value = self.raw(name, default)
        if not isinstance(value, str):
            self.fail(name, "a string", value)
        if choices is not None and value not in choices:
            self.fail(name, f"one of {sorted(choices)}", value)
        return value

    def bool(self, name: str, default: Any = _REQUIRED) -> bool:
        value = self.raw(name, default)
        if not isinstance(value, bool):
            self.fail(name, "true or false", value)
        return value

    def int(self, name: str, default: Any = _REQUIRED, min: int | None = None, max: int | None = None) -> int:
        value = self.raw(name, default)
        if isinstance(value, bool) or not isinstance(value, int):
            self.fail(name, "an integer", value)
        if min is not None and value < min:
            self.fail(name, f"an integer >= {min}" if min != 1 else "a positive integer", value)
        if max is not None and value > max:
            self.fail(name, f"an integer <= {max}", value)
        return value

    def float(self, name: str, default: Any = _REQUIRED, min: float | None = None, positive: bool = False,
              max: float | None = None) -> float:
        value = self.raw(name, default)
        if not is_number(value):
            numeric = isinstance(value, (int, float)) and not isinstance(value, bool)
            self.fail(name, "a finite number" if numeric else "a number", value)
        if positive and value <= 0:
            self.fail(name, "a positive number", value)
        if min is not None and value < min:
            self.fail(name, f"a number >= {min:g}", value)
        if max is not None and value > max:
            self.fail(name, f"a number <= {max:g}", value)
        return float(value)

    def vec(self, name: str, n: int, default: Any = _REQUIRED, bound: float | None = None) -> tuple[float, ...]:
        """n finite numbers; with `bound`, each within [-bound, bound]."""
        value = self.raw(name, default)
        ok = isinstance(value, (list, tuple)) and len(value) == n and all(is_number(v) for v in value)
        if not ok:
            self.fail(name, f"a list of {n} numbers", value)
        if bound is not None and any(abs(v) > bound for v in value):
            self.fail(name, f"a list of {n} numbers within [-{bound:g}, {bound:g}]", value)
        return tuple(float(v) for v in value)

    def str_list(self, name: str, default: Any = _REQUIRED) -> tuple[str, ...]:
        value = self.raw(name, default)
        if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
            self.fail(name, "a list of strings", value)
        return tuple(value)

    def check(self, ok: bool, name: str, expected: str, got: Any = _REQUIRED) -> None:
        if not ok:
            self.fail(name, expected, got)

    def done(self) -> None:
        unknown = sorted(set(self.data) - self._read, key=str)
        if unknown:
            known = ", ".join(sorted(self._read))
            self.fail(str(unknown[0]), f"unknown field (known fields here: {known})")


def apply_overrides(data: dict, overrides: dict[str, Any], parse: Callable[[dict], Any]) -> Any:
    """Apply `key=value` overrides (dotted keys reach into nested mappings) to raw data, then parse it.
    The data is copied only when there is something to override (the parsers only read it)."""
    if not overrides:
        return parse(data)
    data = _deepcopy(data)
    for key, value in overrides.items():
        node = data
        parts = key.split(".")
        for part in parts[:-1]:
            node = node.setdefault(part, {})
        node[parts[-1]] = value
    return parse(data)


def _deepcopy(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _deepcopy(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_deepcopy(v) for v in value]
    return value
