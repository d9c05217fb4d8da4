"""Reading what users hand us: regular files under a size limit, YAML and JSON within limits.

Every input file avoidd reads (scenarios, world files, the daemon's
configuration, signing keys aside, and tlogs) comes through here, so that no
file can hang it, exhaust its memory or end in a traceback:

* only a regular file is read: a FIFO (which would block until someone writes
  to it), a device such as /dev/zero (endless), a directory or a socket is
  refused. The file is opened without blocking and checked on the open
  descriptor, so it cannot be swapped in between;
* at most `max_bytes`: `MAX_TEXT_BYTES` (128 MiB) for YAML and JSON,
  `MAX_TLOG_BYTES` (2 GiB) for telemetry logs, both overridden by
  ``avoidd --max-input-mb N`` (also if the file grows while it is read);
* YAML through PyYAML's C parser (libyaml, `yaml.CSafeLoader`, about four
  times faster on big worlds than the pure-Python one, which stays the
  fallback), safe constructors only; refused with the line and column:
  duplicate keys (YAML says they are an error; PyYAML silently keeps the last),
  nesting deeper than `MAX_DEPTH` (64) levels, more than `MAX_NODES` values
  once aliases are expanded (a "billion laughs" document), and integers of more
  than `MAX_INT_DIGITS` (300) digits (past a float's range they end in an
  OverflowError, past 4,300 digits Python refuses to read them);
* JSON (RFC 8259): duplicate keys, NaN and Infinity (not JSON), integers of
  more than 300 digits and nesting deeper than the parser's recursion guard
  (about 1,000 levels) are refused.

Errors are `error(source, message)`, one line (an `InputError` subclass the
caller names), so the command line prints them as they are with exit code 2.

>>> parse_yaml("a: 1\\nb: [2, 3]\\n", "x.yaml")
{'a': 1, 'b': [2, 3]}
>>> parse_yaml("a: 1\\na: 2\\n", "x.yaml")
Traceback (most recent call last):
avoidd.errors.InputError: x.yaml: is not valid YAML (line 2, column 1: duplicate key 'a')
"""

from __future__ import annotations

import gc
import json
import os
import stat
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import yaml

from avoidd.errors import InputError

MAX_TEXT_BYTES = 128 * 1024 * 1024
MAX_TLOG_BYTES = 2 * 1024 * 1024 * 1024
MAX_DEPTH = 64
MAX_NODES = 20_000_000
MAX_INT_DIGITS = 300
FREEZE_AFTER_OBJECTS = 200_000  # see bulk_loading
_CHUNK = 1 << 20

_Loader: Any = getattr(yaml, "CSafeLoader", None) or yaml.SafeLoader


def _kind(mode: int) -> str:
    for test, name in (
        (stat.S_ISDIR, "a directory"),
        (stat.S_ISFIFO, "a FIFO"),
        (stat.S_ISCHR, "a character device"),
        (stat.S_ISBLK, "a block device"),
        (stat.S_ISSOCK, "a socket"),
    ):
        if test(mode):
            return name
    return "not a regular file"


def read_bytes(path: str | Path, error: type[InputError] = InputError, max_bytes: int = MAX_TEXT_BYTES) -> bytes:
    """The bytes of a regular file of at most `max_bytes`, or `error(path, one line)`."""
    source = str(path)
    try:
        fd = os.open(source, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except FileNotFoundError:
        raise error(source, "no such file") from None
    except OSError as e:
        raise error(source, f"cannot be read: {e.strerror or e}") from None
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise error(source, f"is {_kind(st.st_mode)}: only regular files are read")
        if st.st_size > max_bytes:
            raise error(source, f"is {st.st_size:,} bytes, more than the limit of {max_bytes:,} (--max-input-mb)")
        parts: list[bytes] = []
        total = 0
        while True:
            chunk = os.read(fd, min(_CHUNK, max_bytes + 1 - total))
            if not chunk:
                break
            parts.append(chunk)
            total += len(chunk)
            if total > max_bytes:
                raise error(source, f"grew past the limit of {max_bytes:,} bytes while it was read (--max-input-mb)")
        return b"".join(parts)
    except OSError as e:
        raise error(source, f"cannot be read: {e.strerror or e}") from None
    finally:
        os.close(fd)


def read_text(path: str | Path, error: type[InputError] = InputError, max_bytes: int = MAX_TEXT_BYTES) -> str:
    """The UTF-8 text of a regular file of at most `max_bytes`, or `error(path, one line)`."""
    data = read_bytes(path, error, max_bytes)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise error(str(path), f"is not UTF-8 text (byte {e.start:,}: {e.reason})") from None


class _StrictLoader(_Loader):  # type: ignore[misc, valid-type]
    """Safe YAML, no integers past `MAX_INT_DIGITS` digits (duplicate keys: `_check_nodes`).

    Faster than PyYAML's own on big worlds (10,000 polygons: 200,000 scalars), with the same result:
    `resolve` finds a plain scalar's tag by the same implicit resolvers in the same order, listed once
    per first character instead of concatenated at every scalar; sequences and mappings are built by
    plain functions instead of generators (PyYAML's generators exist for documents with cycles, which
    `_check_nodes` refuses before anything is built).
    """

    def resolve(self, kind: Any, value: Any, implicit: Any) -> Any:
        if kind is yaml.ScalarNode and implicit[0] and not self.yaml_path_resolvers:
            for tag, regexp in _IMPLICIT.get(value[:1], _WILDCARD):
                if regexp.match(value):
                    return tag
            return self.DEFAULT_SCALAR_TAG
        return super().resolve(kind, value, implicit)

    def construct_plain_seq(self, node: Any) -> list[Any]:
        out = []
        for child in node.value:
            # A float the resolver (or a !!float tag) found, in plain decimal: float() reads it as PyYAML does
            # (which drops underscores and reads .inf, .nan and 1:30.5 itself: those go its way).
            if type(child) is yaml.ScalarNode and child.tag == _FLOAT_TAG and ":" not in child.value:
                try:
                    out.append(float(child.value))
                    continue
                except ValueError:
                    pass
            out.append(self.construct_object(child))
        return out

    def construct_plain_map(self, node: Any) -> dict[Any, Any]:
        return dict(self.construct_mapping(node))

    def construct_yaml_int(self, node: Any) -> Any:
        text = str(node.value)
        if sum(c.isdigit() for c in text) > MAX_INT_DIGITS:
            raise yaml.constructor.ConstructorError(
                None, None, f"an integer of more than {MAX_INT_DIGITS} digits", node.start_mark
            )
        return super().construct_yaml_int(node)


_StrictLoader.add_constructor("tag:yaml.org,2002:int", _StrictLoader.construct_yaml_int)
_StrictLoader.add_constructor("tag:yaml.org,2002:seq", _StrictLoader.construct_plain_seq)
_StrictLoader.add_constructor("tag:yaml.org,2002:map", _StrictLoader.construct_plain_map)
_FLOAT_TAG = "tag:yaml.org,2002:float"
_WILDCARD: list[Any] = list(_StrictLoader.yaml_implicit_resolvers.get(None, []))
_IMPLICIT: dict[str, list[Any]] = {
    c: list(rs) + _WILDCARD for c, rs in _StrictLoader.yaml_implicit_resolvers.items() if c is not None
}


def _check_nodes(node: Any) -> None:
    """No duplicate key, depth at most MAX_DEPTH, at most MAX_NODES values counting aliases' expansions; iterative."""
    stack = [(node, 1)]
    count = 0
    while stack:
        n, depth = stack.pop()
        count += 1
        if depth > MAX_DEPTH:
            raise yaml.MarkedYAMLError(problem=f"nests deeper than {MAX_DEPTH} levels", problem_mark=n.start_mark)
        if count > MAX_NODES:
            raise yaml.MarkedYAMLError(
                problem=f"holds more than {MAX_NODES:,} values (aliases included)", problem_mark=n.start_mark
            )
        if isinstance(n, yaml.SequenceNode):
            stack.extend((c, depth + 1) for c in n.value)
        elif isinstance(n, yaml.MappingNode):
            seen: set[tuple[str, str]] = set()
            for k, v in n.value:
                if isinstance(k, yaml.ScalarNode) and k.tag != "tag:yaml.org,2002:merge":
                    # YAML calls a repeated key an error; PyYAML keeps the last one silently.
                    key = (k.tag, k.value)
                    if key in seen:
                        raise yaml.MarkedYAMLError(problem=f"duplicate key {k.value!r}"[:80], problem_mark=k.start_mark)
                    seen.add(key)
                stack.append((k, depth + 1))
                stack.append((v, depth + 1))


def parse_yaml(text: str, source: str, error: type[InputError] = InputError) -> Any:
    """The document of a YAML text (None when empty), or `error(source, one line with the line and column)`."""
    loader = _StrictLoader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        _check_nodes(node)
        return loader.construct_document(node)
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark is not None else "somewhere"
        problem = getattr(e, "problem", None) or str(e).splitlines()[0]
        raise error(source, f"is not valid YAML ({where}: {problem})") from None
    except (ValueError, OverflowError, RecursionError) as e:  # e.g. a date past year 9999
        raise error(source, f"is not valid YAML ({type(e).__name__}: {str(e)[:80]})") from None
    finally:
        loader.dispose()


class _JsonRefusal(ValueError):
    """What the hooks below refuse (json.loads passes their exceptions on as they are)."""


def _object(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    d = dict(pairs)
    if len(d) != len(pairs):
        seen: set[str] = set()
        for k, _ in pairs:
            if k in seen:
                raise _JsonRefusal(f"duplicate key {k!r}"[:80])
            seen.add(k)
    return d


def _int(text: str) -> int:
    if len(text) > MAX_INT_DIGITS + 1:
        raise _JsonRefusal(f"an integer of more than {MAX_INT_DIGITS} digits")
    return int(text)


def _constant(name: str) -> Any:
    raise _JsonRefusal(f"{name} is not a JSON value")


def parse_json(text: str, source: str, error: type[InputError] = InputError) -> Any:
    """The document of a JSON text, or `error(source, one line)`."""
    try:
        return json.loads(text, object_pairs_hook=_object, parse_int=_int, parse_constant=_constant)
    except json.JSONDecodeError as e:
        raise error(source, f"is not valid JSON (line {e.lineno}, column {e.colno}: {e.msg})") from None
    except _JsonRefusal as e:
        raise error(source, f"is not valid JSON ({e})") from None
    except RecursionError:
        raise error(source, "is not valid JSON (it nests deeper than the parser allows, about 1,000 levels)") from None


def prepare_output_dir(path: str | Path, flag: str = "--out") -> Path:
    """`path` as a directory to write into, created if missing; InputError naming `flag` when it cannot be."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise InputError(flag, f"{p} exists and is not a directory")
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise InputError(flag, f"cannot create the directory {p}: {e.strerror or e}") from None
    if not os.access(p, os.W_OK):
        raise InputError(flag, f"the directory {p} is not writable")
    return p


@contextmanager
def bulk_loading() -> Iterator[None]:
    """The cyclic garbage collector paused while a big world is built (restored after, as it was).

    A world file of 200,000 zones allocates millions of small tuples; the collector,
    which scans every live container each time a generation fills, takes half
    the loading time (and more as the world grows). Reference counting still frees
    everything that is not a cycle, and loading makes no cycles worth waiting for.

    When more than `FREEZE_AFTER_OBJECTS` containers were made, what is alive is moved to the
    collector's permanent generation (`gc.freeze`) before it is switched back on: the world just
    built lives as long as the flight, and the collector would otherwise scan all of it at once on
    its next pass (0.4 s for 200,000 zones, their 2 million tuples) and again at each full pass.
    Frozen objects are still freed by reference counting when the last reference goes; only a
    reference cycle among the objects alive at that moment would be kept (loading makes none).
    """
    was = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was:
            if gc.get_count()[0] > FREEZE_AFTER_OBJECTS:
                gc.freeze()
            gc.enable()


@contextmanager
def frozen_for_flight(collect: bool = True) -> Iterator[None]:
    """A flight with the collector's view of what was alive before it frozen (`gc.freeze`), unfrozen after.

    Around the flight of a process that flies (`avoidd run`, `avoidd --sim`, sim-bridge's emulator), once it is
    set up: what is alive then (the modules imported, NumPy's, shapely's and pymavlink's tables, the
    configuration, the world) lives as long as the flight, and a full pass of the collector over it took 96 ms of
    the daemon's event loop 3.8 s into `avoidd --sim examples/fig7_13_mixed.yaml --speedup 2` (at speedup 2 a
    position 192 ms late: one latency warning in every run). Meanwhile a pass walks only what the flight made;
    after it, the frozen objects are the collector's again (nothing is kept; `bulk_loading`'s frozen world too, at
    the flight's end). `collect`: one pass first, so that
    the garbage of setting up is not frozen with it (the tests' in-process flights skip it: 35-177 ms each in a
    test process, where at speedup 4-8 such a pass is up to 1.4 simulated seconds flown blind: tests/loopback.py).
    """
    if collect:
        gc.collect()
    gc.freeze()
    try:
        yield
    finally:
        gc.unfreeze()
