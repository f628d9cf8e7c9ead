"""YAML with bounds: nesting depth, alias expansion, duplicate keys, values the constructor rejects.

``yaml.safe_load`` composes nested collections recursively (a file of 10000 ``[`` ends in a
RecursionError), expands aliases without limit when the result is walked (the "billion laughs":
nine anchors of nine aliases each are 387 million values), keeps the last of two equal keys
silently, and raises plain ``ValueError``/``OverflowError`` for an integer of more than 4300 digits
or a date in year 0.  :func:`load` raises :class:`YamlLimitError` (a ``yaml.YAMLError``) for each,
with the dotted path of the value and its line, before anything is built or walked.
"""

from __future__ import annotations

from typing import Any

import yaml
from yaml.events import AliasEvent
from yaml.nodes import ScalarNode

MAX_DEPTH = 32
"""Nested collections allowed (a scenario needs 6, a rosbag2 metadata.yaml 5)."""
MAX_VALUES = 100_000
"""Values (scalars and collections) in a document once every alias is expanded."""

_MERGE = "tag:yaml.org,2002:merge"


class YamlLimitError(yaml.YAMLError):
    """One bounded problem of a YAML text; ``path`` is the dotted path of the value ("" for the
    document), ``message`` the problem (with its line)."""

    def __init__(self, path: str, message: str):
        self.path = path
        self.message = message
        super().__init__(f"{path}: {message}" if path else message)


def _short(text: str, n: int = 40) -> str:
    """A key as a path shows it: on one line, shortened."""
    if not text.isprintable():
        text = repr(text)
    return text if len(text) <= n else f"{text[: n // 2]}...{text[-n // 2 + 3:]} ({len(text)} characters)"


class _BoundedLoader(yaml.SafeLoader):
    def __init__(self, stream: Any, *, duplicates: bool):
        super().__init__(stream)
        self._duplicates_allowed = duplicates
        self._depth = 0
        self._values = 0
        self._sizes: dict[int, int] = {}  # anchored node -> values it expands to
        self._keys: list[str] = []  # the path to the node being composed
        self._paths: dict[int, str] = {}  # scalar node -> its path (for constructor errors)

    # --- composing: depth, size, paths, duplicate keys -------------------------------------------

    def path(self) -> str:
        out = ""
        for k in self._keys:
            out = out + k if k.startswith("[") or not out else f"{out}.{k}"
        return out

    def compose_node(self, parent: Any, index: Any) -> Any:
        if parent is not None:  # the root has no name; a key's own node is "(key)"
            label = f"[{index}]" if isinstance(index, int) else (
                _short(str(index.value)) if isinstance(index, ScalarNode) else "(key)")
            self._keys.append(label)
        try:
            mark = self.peek_event().start_mark  # type: ignore[no-untyped-call]
            if self.check_event(AliasEvent):
                node = super().compose_node(parent, index)
                self._count(self._sizes.get(id(node), 1), mark)
                return node
            self._count(1, mark)
            before = self._values
            collection = not self.check_event(yaml.ScalarEvent)
            if collection:
                self._depth += 1
                if self._depth > MAX_DEPTH:
                    top = self._keys[0] if self._keys and not self._keys[0].startswith("[") else ""
                    raise YamlLimitError(
                        top,
                        f"nested more than {MAX_DEPTH} levels deep (at line {mark.line + 1}, column {mark.column + 1})",
                    )
            node = super().compose_node(parent, index)
            if collection:
                self._depth -= 1
            self._paths[id(node)] = self.path()
            self._sizes[id(node)] = self._values - before + 1
            return node
        finally:
            if parent is not None:
                self._keys.pop()

    def _count(self, n: int, mark: Any) -> None:
        self._values += n
        if self._values > MAX_VALUES:
            raise YamlLimitError(
                "", f"expands to more than {MAX_VALUES} values (YAML aliases; at line {mark.line + 1})"
            )

    def compose_mapping_node(self, anchor: Any) -> Any:  # PyYAML's, plus duplicate keys
        node = super().compose_mapping_node(anchor)
        if not self._duplicates_allowed:
            seen: dict[tuple[str, str], int] = {}
            for key, _ in node.value:
                if not isinstance(key, ScalarNode) or key.tag == _MERGE:
                    continue
                ident = (key.tag, key.value)
                line = key.start_mark.line + 1
                if ident in seen:
                    self._keys.append(_short(str(key.value)))
                    path = self.path()
                    self._keys.pop()
                    where = f"lines {seen[ident]} and {line}" if seen[ident] != line else f"line {line}, twice"
                    raise YamlLimitError(path, f"duplicate key (at {where})")
                seen[ident] = line
        return node

    # --- constructing: what PyYAML lets escape as ValueError / OverflowError ---------------------

    def construct_object(self, node: Any, deep: bool = False) -> Any:
        try:
            return super().construct_object(node, deep)
        except (ValueError, OverflowError) as exc:
            path = self._paths.get(id(node), "")
            where = f"at line {node.start_mark.line + 1}"
            text = str(node.value)
            if "integer string conversion" in str(exc):
                problem = f"a number of {len(text)} digits is too long to read (at most 4300; {where})"
            else:
                problem = f"cannot read {_short(text)!r}: {exc} ({where})"
            raise YamlLimitError(path, problem) from None


def load(text: str, *, duplicates: bool = False) -> Any:
    """``yaml.safe_load(text)`` within :data:`MAX_DEPTH` and :data:`MAX_VALUES`; a duplicate key is
    an error unless ``duplicates``.  Raises ``yaml.YAMLError`` (:class:`YamlLimitError` for the bounds)."""
    loader = _BoundedLoader(text, duplicates=duplicates)
    try:
        return loader.get_single_data()
    except RecursionError:  # a construct no bound above foresaw: still one YAML error
        raise YamlLimitError("", "nested too deeply to read") from None
    finally:
        loader.dispose()


__all__ = ["MAX_DEPTH", "MAX_VALUES", "YamlLimitError", "load"]
