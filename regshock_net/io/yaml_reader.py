"""Safe YAML loading that remembers line numbers of mappings, keys and sequences."""
from __future__ import annotations

import re
import stat
from pathlib import Path
from typing import Any, Iterator

import yaml

from ..core.errors import NetlistError

__all__ = ["LineDict", "LineList", "load_yaml", "load_yaml_file", "read_text_file"]

MAX_BYTES = 4 * 1024 * 1024      # a netlist larger than this is refused before it is parsed
MAX_NODES = 200_000               # YAML nodes after aliases are expanded (alias bombs)
MAX_DEPTH = 64                    # nesting of mappings and sequences
_MERGE_TAG = "tag:yaml.org,2002:merge"
_PYTHON_TAG = "tag:yaml.org,2002:python/"


class LineDict(dict):
    """A dict from YAML: ``.line`` is the mapping's 1-based line, ``.key_lines`` each key's."""

    def __init__(self, *args: Any, **kwargs: Any):
        super().__init__(*args, **kwargs)
        self.line: int | None = None
        self.key_lines: dict[Any, int] = {}

    def line_of(self, key: Any) -> int | None:
        """Line of *key*, else of the mapping itself."""
        return self.key_lines.get(key, self.line)


class LineList(list):
    """A list from YAML: ``.line`` is the sequence's 1-based line."""

    def __init__(self, *args: Any):
        super().__init__(*args)
        self.line: int | None = None


def _short_tag(tag: str) -> str:
    return "!!" + tag[len("tag:yaml.org,2002:"):] if tag.startswith("tag:yaml.org,2002:") else tag


class _Loader(yaml.SafeLoader):
    """SafeLoader producing LineDict/LineList and refusing every unknown tag."""

    filename = "<string>"

    def error(self, message: str, node) -> NetlistError:
        return NetlistError(message, file=self.filename, line=node.start_mark.line + 1)

    def compose_node(self, parent, index):
        """Compose one node, refusing nesting deeper than MAX_DEPTH (with its line) before
        the recursive composer can exhaust the stack."""
        self._depth = getattr(self, "_depth", 0) + 1
        try:
            if self._depth > MAX_DEPTH:
                raise self.error(f"the YAML is nested more than {MAX_DEPTH} levels deep", self.peek_event())
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1

    def check_duplicates(self, node: yaml.MappingNode) -> None:
        seen: set[Any] = set()
        for key_node, _ in node.value:
            if key_node.tag == _MERGE_TAG:
                continue
            key = self.construct_object(key_node, deep=True)
            try:
                duplicate = key in seen
            except TypeError:
                raise self.error("a mapping key must be a plain value", key_node) from None
            if duplicate:
                raise self.error(f"duplicate key '{key}' in one mapping", key_node)
            seen.add(key)


def _construct_map(loader: _Loader, node: yaml.MappingNode) -> Iterator[LineDict]:
    data = LineDict()
    data.line = node.start_mark.line + 1
    yield data
    loader.check_duplicates(node)
    loader.flatten_mapping(node)
    for key_node, value_node in node.value:
        key = loader.construct_object(key_node, deep=True)
        data[key] = loader.construct_object(value_node, deep=False)
        data.key_lines[key] = key_node.start_mark.line + 1


def _construct_seq(loader: _Loader, node: yaml.SequenceNode) -> Iterator[LineList]:
    data = LineList()
    data.line = node.start_mark.line + 1
    yield data
    data.extend(loader.construct_sequence(node))


def _refuse_python(loader: _Loader, suffix: str, node: yaml.Node) -> Any:
    raise loader.error("Python tags are not allowed (the netlist is read with a safe "
                       f"loader): {_short_tag(_PYTHON_TAG + suffix)}", node)


def _refuse_unknown(loader: _Loader, node: yaml.Node) -> Any:
    raise loader.error(f"unknown YAML tag '{_short_tag(node.tag)}' is not allowed", node)


def _construct_int(loader: _Loader, node: yaml.ScalarNode) -> int:
    try:
        return yaml.SafeLoader.construct_yaml_int(loader, node)
    except ValueError:
        raise loader.error(f"the number '{str(node.value)[:20]}...' has {len(str(node.value))} digits; "
                           f"write it with an exponent (1e30)", node) from None


_Loader.add_constructor("tag:yaml.org,2002:int", _construct_int)
_Loader.add_constructor("tag:yaml.org,2002:map", _construct_map)
_Loader.add_constructor("tag:yaml.org,2002:seq", _construct_seq)
_Loader.add_multi_constructor(_PYTHON_TAG, _refuse_python)
_Loader.add_constructor(None, _refuse_unknown)


def _syntax_error(exc: yaml.YAMLError, filename: str) -> NetlistError:
    mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
    line = mark.line + 1 if mark is not None else None
    problem = getattr(exc, "problem", None) or str(exc)
    context = getattr(exc, "context", None)
    text = f"{context}, {problem}" if context else problem
    if _PYTHON_TAG in text or "!!python/" in text:
        return NetlistError("Python tags are not allowed (the netlist is read with a safe "
                            "loader)", file=filename, line=line)
    text = re.sub(r"\s+", " ", text).strip()
    return NetlistError(f"YAML syntax error: {text}", file=filename, line=line)


def _check_size(node: yaml.Node, filename: str) -> None:
    """Refuse documents whose expanded size (every alias counted where it is used) or depth
    exceed the limits: an alias bomb is refused before anything is built from it."""
    sizes: dict[int, int] = {}
    stack = [(node, 1, False)]
    while stack:
        n, depth, done = stack.pop()
        if depth > MAX_DEPTH:
            raise NetlistError(f"the YAML is nested more than {MAX_DEPTH} levels deep",
                               file=filename, line=n.start_mark.line + 1)
        children = [c for pair in n.value for c in pair] if isinstance(n, yaml.MappingNode) else \
            list(n.value) if isinstance(n, yaml.SequenceNode) else []
        if id(n) in sizes:
            continue
        if not done and children:
            stack.append((n, depth, True))
            stack.extend((c, depth + 1, False) for c in children if id(c) not in sizes)
            continue
        total = 1 + sum(sizes.get(id(c), 1) for c in children)
        if total > MAX_NODES:
            raise NetlistError(f"the YAML expands to more than {MAX_NODES} nodes (anchors and aliases "
                               f"repeated inside each other); write the values out or use fewer aliases",
                               file=filename, line=n.start_mark.line + 1)
        sizes[id(n)] = total


def load_yaml(text: str, filename: str = "<string>") -> Any:
    """Parse YAML *text* safely; mappings are LineDict and sequences LineList. Inputs over
    MAX_BYTES, nested over MAX_DEPTH or expanding (through aliases) to over MAX_NODES nodes,
    and control characters such as NUL, are refused with a NetlistError."""
    if len(text) > MAX_BYTES:
        raise NetlistError(f"the netlist is {len(text)} characters long; at most {MAX_BYTES} are read",
                           file=filename)
    nul = text.find("\0")
    if nul >= 0:
        raise NetlistError("the file contains a NUL byte (is it a binary file?)", file=filename,
                           line=text.count("\n", 0, nul) + 1)
    loader = None
    try:
        loader = _Loader(text)
        loader.filename = filename
        node = loader.get_single_node()
        if node is None:
            return None
        _check_size(node, filename)
        return loader.construct_document(node)
    except NetlistError:
        raise
    except yaml.YAMLError as exc:
        raise _syntax_error(exc, filename) from None
    except RecursionError:
        raise NetlistError(f"the YAML is nested too deeply (at most {MAX_DEPTH} levels)", file=filename) from None
    except ValueError as exc:                   # e.g. an integer of more than 4300 digits
        raise NetlistError(f"cannot read a value: {str(exc).split(';')[0]}", file=filename) from None
    finally:
        if loader is not None:
            loader.dispose()


def read_text_file(path: str | Path, limit: int = MAX_BYTES, what: str = "file") -> str:
    """Text of a regular file of at most `limit` bytes (NetlistError otherwise): devices such
    as /dev/zero, pipes and directories are refused before a byte is read."""
    return decode_text(read_file_bytes(path, limit, what), path, what)


def decode_text(data: bytes, path: str | Path, what: str = "file") -> str:
    """The UTF-8 text of a file's bytes (NetlistError naming the file otherwise)."""
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        raise NetlistError(f"cannot read {what} {path}: it is not UTF-8 text") from None


def read_file_bytes(path: str | Path, limit: int = MAX_BYTES, what: str = "file") -> bytes:
    """The bytes of a regular file of at most `limit` bytes, as ``read_text_file`` reads them."""
    p = Path(path)
    try:
        st = p.stat()
    except OSError as exc:
        raise NetlistError(f"cannot read {what} {path}: {exc.strerror or exc}") from None
    if not stat.S_ISREG(st.st_mode):
        raise NetlistError(f"cannot read {what} {path}: not a regular file")
    if st.st_size > limit:
        raise NetlistError(f"{what} {path} is {st.st_size} bytes; at most {limit} are read")
    try:
        with open(p, "rb") as fh:
            data = fh.read(limit + 1)
    except OSError as exc:
        raise NetlistError(f"cannot read {what} {path}: {exc.strerror or exc}") from None
    if len(data) > limit:
        raise NetlistError(f"{what} {path} is over {limit} bytes; at most {limit} are read")
    return data


def load_yaml_file(path: str | Path) -> Any:
    """Read and parse the YAML file at *path* (a regular file of at most MAX_BYTES)."""
    return load_yaml(read_text_file(path, what="netlist"), str(path))
