"""A YAML loader for untrusted specs: bounded in size, in expanded nodes, and strict about keys.

`yaml.safe_load` constructs no objects from tags, but it still lets a few hundred bytes of nested
aliases expand into billions of nodes (a "billion laughs" spec took 50 s and 3 GB before anything
checked it), and it keeps the last of two equal keys silently. This loader refuses, before any
Python object is built:
- files over MAX_BYTES, and bytes that are not UTF-8 text;
- documents whose node count, with every alias expanded, exceeds MAX_NODES (the count is taken
  over the composed node graph, memoised per node, so checking is linear in the file's size);
- recursive aliases (an anchor used inside itself);
- a key given twice in one mapping.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from sila_core.errors import ConfigError
from sila_core.errors import shown as _shown
from sila_core.util.io import check_input_file

MAX_BYTES = 256 * 1024  # the largest shipped spec is about 2 KB
MAX_NODES = 20_000  # scalars, lists and mappings after alias expansion
MAX_SHOWN = 60


def shown(value: Any, limit: int = MAX_SHOWN) -> str:
    """repr(value) cut to `limit` characters, for error messages about untrusted input."""
    return _shown(value, limit)


class _BoundedLoader(yaml.SafeLoader):
    def compose_document(self) -> yaml.Node:
        node = super().compose_document()
        _expanded_size(node, {}, set())
        return node

    def construct_mapping(self, node: yaml.Node, deep: bool = False) -> dict[Any, Any]:
        if isinstance(node, yaml.MappingNode):
            self.flatten_mapping(node)
            seen: set[Any] = set()
            for key_node, _ in node.value:
                key = self.construct_object(key_node, deep=True)
                try:
                    duplicate = key in seen
                except TypeError:  # an unhashable key: construct_mapping reports it
                    break
                if duplicate:
                    line = key_node.start_mark.line + 1
                    raise ConfigError(f"line {line}: key {shown(key)} given twice, expected each key once")
                seen.add(key)
        return super().construct_mapping(node, deep=deep)


def _expanded_size(node: yaml.Node, memo: dict[int, int], open_nodes: set[int]) -> int:
    key = id(node)
    if key in memo:
        return memo[key]
    if key in open_nodes:
        raise ConfigError(f"line {node.start_mark.line + 1}: an alias refers to its own anchor, expected no recursion")
    size = 1
    if isinstance(node, (yaml.SequenceNode, yaml.MappingNode)):
        open_nodes.add(key)
        children = node.value if isinstance(node, yaml.SequenceNode) else [n for pair in node.value for n in pair]
        for child in children:
            size += _expanded_size(child, memo, open_nodes)
            if size > MAX_NODES:
                raise ConfigError(
                    f"line {node.start_mark.line + 1}: more than {MAX_NODES} values once aliases are expanded, "
                    "expected a sweep spec (write the values out instead of nesting aliases)"
                )
        open_nodes.discard(key)
    memo[key] = size
    return size


def loads(text: str) -> Any:
    """Parse one YAML document with the limits above; errors are ConfigError (one line) or yaml.YAMLError."""
    return yaml.load(text, Loader=_BoundedLoader)  # noqa: S506 - a SafeLoader subclass


def load_file(path: Path) -> Any:
    """Read and parse a YAML file with the limits above. Errors are ConfigError naming `path`."""
    if path.exists() and not path.is_dir():
        check_input_file(path, "a YAML spec file", ConfigError)  # a FIFO would block the read forever
    try:
        size = path.stat().st_size
        if size > MAX_BYTES:
            raise ConfigError(f"{path}: {size} bytes, expected a YAML spec of at most {MAX_BYTES} bytes")
        raw = path.read_bytes()
    except OSError as exc:
        raise ConfigError(f"{path}: cannot be read ({exc.strerror or type(exc).__name__}), expected a readable YAML file") from None
    if len(raw) > MAX_BYTES:  # grew since stat
        raise ConfigError(f"{path}: more than {MAX_BYTES} bytes, expected a YAML spec of at most {MAX_BYTES} bytes")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ConfigError(f"{path}: not UTF-8 text (byte {exc.start}), expected a YAML spec") from None
    try:
        return loads(text)
    except ConfigError as exc:
        raise ConfigError(f"{path}: {exc}") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark is not None else ""
        problem = getattr(exc, "problem", None)
        raise ConfigError(f"{path}: not valid YAML{where}{f' ({shown(problem)[1:-1]})' if problem else ''}") from None
    except RecursionError:
        raise ConfigError(f"{path}: nested too deeply, expected a sweep spec") from None
    except ValueError as exc:  # e.g. an integer of more digits than Python converts
        raise ConfigError(f"{path}: a value cannot be read ({shown(str(exc))[1:-1]}), expected a sweep spec") from None


def shown_key(key: Any) -> str:
    """A mapping key for a message: the string itself (cut), or the repr of anything else."""
    return shown(key)[1:-1] if isinstance(key, str) else shown(key)
