"""Safe YAML loading that remembers line numbers of mappings, keys and sequences."""
from __future__ import annotations

import re
from pathlib import Path
from typing import Any, Iterator

import yaml

from ..core.errors import NetlistError

__all__ = ["LineDict", "LineList", "load_yaml", "load_yaml_file"]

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

    def error(self, message: str, node: yaml.Node) -> NetlistError:
        return NetlistError(message, file=self.filename, line=node.start_mark.line + 1)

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


def load_yaml(text: str, filename: str = "<string>") -> Any:
    """Parse YAML *text* safely; mappings are LineDict and sequences LineList."""
    loader = _Loader(text)
    loader.filename = filename
    try:
        return loader.get_single_data()
    except NetlistError:
        raise
    except yaml.YAMLError as exc:
        raise _syntax_error(exc, filename) from None
    finally:
        loader.dispose()


def load_yaml_file(path: str | Path) -> Any:
    """Read and parse the YAML file at *path*."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        reason = getattr(exc, "strerror", None) or str(exc)
        raise NetlistError(f"cannot read {path}: {reason}") from None
    return load_yaml(text, str(path))
