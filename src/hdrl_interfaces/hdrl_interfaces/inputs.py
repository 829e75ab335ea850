"""The one way user YAML is read: scenario and config files, ``--set`` values, presets (issue 8).

Every user input is hostile until proven otherwise:

* a file must be a regular file of at most :data:`MAX_FILE_BYTES` (1 MB; the shipped files are
  < 5 kB), read with a bounded read, so ``/dev/zero`` or a 50 MB file fail at once;
* it must be UTF-8 text, and not empty (an empty document is not a config that means "defaults");
* a mapping must not repeat a key (YAML would keep the last one silently);
* aliases may not expand the document beyond :data:`MAX_NODES` nodes (a "billion laughs" bomb of
  1 kB would otherwise be millions of nodes once walked), may not be recursive, and nesting is at
  most :data:`MAX_DEPTH` deep;
* numbers in YAML 1.2 form (``1e12``, ``-3E-5``) are numbers, as they are for every YAML 1.2
  reader, not the strings PyYAML's YAML 1.1 resolver makes of them.

Problems raise :class:`ConfigError` (a ``ValueError``) with one ``source: problem`` line each;
:func:`short` is the bounded ``repr`` every error message uses to echo a user value.
"""

from __future__ import annotations

import os
import re
import reprlib
import stat
from pathlib import Path
from typing import Any

import yaml

MAX_FILE_BYTES = 1_000_000  # a scenario or config file; the largest legal scenario (32 x 32) is ~5 kB
MAX_VALUE_CHARS = 10_000  # one --set value
MAX_NODES = 100_000  # YAML nodes after alias expansion
MAX_DEPTH = 64  # nesting of sequences and mappings
MAX_PROBLEMS = 20  # problems listed per error (then "... and N more")

_repr = reprlib.Repr()
_repr.maxlevel = 2
_repr.maxlist = _repr.maxtuple = _repr.maxdict = _repr.maxset = 6
_repr.maxstring = 60
_repr.maxother = 60
_repr.maxlong = 40


def short(value: Any) -> str:
    """``repr(value)``, bounded in length and in work (nested and shared structures are cut)."""
    try:
        return _repr.repr(value)
    except Exception:  # noqa: BLE001 - a repr must never fail an error message
        return f"<{type(value).__name__}>"


def key_text(key: Any) -> str:
    """A mapping key for a message: as written when it is a short printable name, else :func:`short`."""
    if isinstance(key, str) and key and len(key) <= 60 and key.isprintable() and key.strip() == key:
        return key
    return short(key)


def check_known_keys(data: dict, allowed: list[str], where: str, problems: list[str]) -> None:
    """Append ``where.key: unknown key (allowed here: ...)`` for each key of ``data`` not in ``allowed``
    (listed in the order given); ``where`` is the mapping's dotted path, "" at the top."""
    for key in data:
        if key not in allowed:
            problems.append(f"{where + '.' if where else ''}{key_text(key)}: unknown key "
                            f"(allowed here: {', '.join(allowed)})")


class UsageError(Exception):
    """A user mistake that is not a config problem (e.g. a missing run directory); exit 2."""


class ConfigError(ValueError):
    """A bad config, scenario or other user input.  ``problems`` holds one ``file: field: problem``
    line each.  (Defined here, re-exported by :mod:`hdrl_interfaces.config` and :mod:`hdrl_planner.inputs`.)"""

    def __init__(self, problems: list[str]) -> None:
        if len(problems) > MAX_PROBLEMS:  # 20 000 unknown keys are not 20 000 lines of help
            more = len(problems) - MAX_PROBLEMS
            head = problems[0].split(": ", 1)[0]
            problems = [*problems[:MAX_PROBLEMS], f"{head}: ... and {more} more problem{'s' if more > 1 else ''}"]
        super().__init__("\n".join(problems))
        self.problems = problems


class _Loader(yaml.SafeLoader):
    """SafeLoader that refuses duplicate keys and reads YAML 1.2 exponent floats."""


# YAML 1.2 floats that the YAML 1.1 resolver leaves as strings: 1e12, 2E-3, 5.e+4 (no dot needed)
_FLOAT12 = re.compile(r"^[-+]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)[eE][-+]?[0-9]+$")
_Loader.add_implicit_resolver("tag:yaml.org,2002:float", _FLOAT12, list("-+0123456789."))


def _construct_mapping(loader: _Loader, node: yaml.MappingNode, deep: bool = False) -> dict:
    seen: dict[Any, int] = {}
    for key_node, _ in node.value:
        if key_node.tag == "tag:yaml.org,2002:merge":
            continue
        key = loader.construct_object(key_node, deep=True)
        try:
            hash(key)
        except TypeError:
            raise yaml.constructor.ConstructorError(
                None, None, "a key that is a list or mapping", key_node.start_mark) from None
        if key in seen:
            raise yaml.constructor.ConstructorError(
                None, None, f"duplicate key {short(key)} (first on line {seen[key] + 1})", key_node.start_mark)
        seen[key] = key_node.start_mark.line
    return yaml.SafeLoader.construct_mapping(loader, node, deep)


_Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)


def _check_graph(root: yaml.Node) -> None:
    """Refuse recursion, nesting deeper than MAX_DEPTH and more than MAX_NODES expanded nodes.

    The expanded size of a node is 1 + the sizes of its children, memoised per node object, so a
    bomb of k nested levels of n aliases costs k steps to measure, not n^k."""
    size: dict[int, int] = {}
    active: set[int] = set()

    def walk(node: yaml.Node, depth: int) -> int:
        key = id(node)
        if key in size:
            return size[key]
        if key in active:
            raise ValueError("a recursive alias (a node that contains itself)")
        if depth > MAX_DEPTH:
            raise ValueError(f"nested more than {MAX_DEPTH} levels deep")
        total = 1
        if isinstance(node, (yaml.SequenceNode, yaml.MappingNode)):
            active.add(key)
            children = node.value if isinstance(node, yaml.SequenceNode) else [c for kv in node.value for c in kv]
            for child in children:
                total += walk(child, depth + 1)
                if total > MAX_NODES:
                    raise ValueError(f"more than {MAX_NODES} values once its aliases are expanded "
                                     "(an alias bomb?)")
            active.discard(key)
        size[key] = total
        return total

    walk(root, 0)


def load_yaml_text(text: str, source: str) -> Any:
    """Parse one YAML document with the limits above; ConfigError naming ``source``."""
    loader = None
    try:
        loader = _Loader(text)  # the reader refuses control characters here already
        root = loader.get_single_node()
        if root is None:
            return None
        _check_graph(root)
        return loader.construct_document(root)
    except yaml.YAMLError as exc:
        raise ConfigError([f"{source}: not valid YAML: {_yaml_problem(exc)}"]) from None
    except ValueError as exc:  # _check_graph; int() of a 5000-digit number
        raise ConfigError([f"{source}: refused YAML: {_bounded(str(exc))}"]) from None
    except RecursionError:
        raise ConfigError([f"{source}: refused YAML: nested too deeply"]) from None
    finally:
        if loader is not None:
            loader.dispose()


def _yaml_problem(exc: yaml.YAMLError) -> str:
    """One line: where (line, column) and what, without PyYAML's multi-line excerpt."""
    if isinstance(exc, yaml.reader.ReaderError):
        char = chr(exc.character) if isinstance(exc.character, int) else str(exc.character)
        return (f"character {char!r} at position {exc.position} is not allowed (control characters and "
                "bytes that are not UTF-8 are not YAML text)")
    if isinstance(exc, yaml.MarkedYAMLError):
        mark = exc.problem_mark or exc.context_mark
        where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark is not None else ""
        what = " ".join(p for p in (exc.context, exc.problem) if p)
        return _bounded(where + what)
    return _bounded(" ".join(str(exc).split()))


def _bounded(text: str, limit: int = 400) -> str:
    return text if len(text) <= limit else text[:limit] + " ..."


def read_text_file(path: str | Path, limit: int = MAX_FILE_BYTES) -> str:
    """The UTF-8 text of a regular file of at most ``limit`` bytes (ConfigError otherwise)."""
    path = Path(path)
    try:
        st = os.stat(path)  # before open(): opening a FIFO would block
        if stat.S_ISDIR(st.st_mode):
            raise ConfigError([f"{path}: cannot read: is a directory, not a file"])
        if not stat.S_ISREG(st.st_mode):
            raise ConfigError([f"{path}: cannot read: not a regular file"])
        if st.st_size > limit:
            raise ConfigError([f"{path}: too large: {st.st_size} bytes, the limit is {limit}"])
        with open(path, "rb") as f:
            data = f.read(limit + 1)
    except OSError as exc:
        raise ConfigError([f"{path}: cannot read: {exc.strerror or exc}"]) from None
    if len(data) > limit:
        raise ConfigError([f"{path}: too large: more than {limit} bytes"])
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        raise ConfigError([f"{path}: not UTF-8 text: byte 0x{data[exc.start]:02x} at offset {exc.start} "
                          f"(line {line})"]) from None


def yaml_files_in(folder: str | Path) -> list[Path]:
    """The YAML files of a folder (``*.yaml`` and ``*.yml``, sorted by path): what the commands that
    take a folder read (``hdrl eval --scenario``, ``hdrl validate``, the experiment files)."""
    folder = Path(folder)
    return sorted([*folder.glob("*.yaml"), *folder.glob("*.yml")])


def read_yaml_file(path: str | Path, *, allow_empty: bool = False) -> Any:
    """Read and parse a user YAML file; an empty file (no document) is an error unless allowed."""
    text = read_text_file(path)
    data = load_yaml_text(text, str(path))
    if data is None and not allow_empty:
        raise ConfigError([f"{path}: empty: the file holds no YAML document"])
    return data


def load_yaml_value(text: str, source: str) -> Any:
    """A ``--set`` value: one YAML scalar or flow collection of at most MAX_VALUE_CHARS."""
    if len(text) > MAX_VALUE_CHARS:
        raise ConfigError([f"{source}: value too long ({len(text)} characters, the limit is {MAX_VALUE_CHARS})"])
    return load_yaml_text(text, source)
