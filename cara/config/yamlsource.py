"""YAML text -> plain data plus a map from key paths to line numbers.

The YAML parser of every cara configuration file (layouts, strategies, training configs,
sweeps, rule files; :mod:`cara.config` is its one caller). The text is composed once into PyYAML's node tree (which
keeps each node's start mark) and constructed from that tree, so line numbers and data come
from the same parse. Safe loading only: no Python objects are ever constructed.

Two departures from bare ``yaml.safe_load``, both on the side of catching typos:
- a mapping with the same key twice is an error (PyYAML silently keeps the last one);
- ``1e-3`` and ``2E5`` are numbers (YAML 1.2), not strings as in YAML 1.1.

Bounded work: composing stops after :data:`MAX_NODES` nodes or :data:`MAX_DEPTH` levels of
nesting, and the node tree is refused when its aliases expand it to more than
:data:`MAX_NODES` nodes (a "billion laughs" bomb) or an alias refers to its own anchor (a
cycle). The expanded size is counted once per distinct node (memoised), so the check itself
is linear in the composed tree; nothing downstream ever walks an unbounded document.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass

import yaml

from cara.errors import Issue

__all__ = ["YamlDocument", "parse_yaml", "format_key_path", "MAX_NODES", "MAX_DEPTH"]

#: Most nodes a config file may have, counting every node an alias stands for (a hand-written
#: layout has a few hundred; a 1,000-corner polygon about 3,000).
MAX_NODES = 50_000
#: Deepest nesting of mappings and sequences (a layout nests about 6 levels).
MAX_DEPTH = 64


class _TooBig(Exception):
    """Raised inside the composer when a limit is passed: (message, found, expected, line)."""


class _BoundedComposer(yaml.composer.Composer):
    """PyYAML's composer, counting nodes and nesting levels (raises :class:`_TooBig`)."""

    def _init_bounds(self) -> None:
        yaml.composer.Composer.__init__(self)
        self._nodes = 0
        self._depth = 0
        self._aliases = 0

    def compose_node(self, parent, index):
        if self.check_event(yaml.events.AliasEvent):
            self._aliases += 1
        self._nodes += 1
        self._depth += 1
        try:
            if self._nodes > MAX_NODES or self._depth > MAX_DEPTH:
                line = self.peek_event().start_mark.line + 1
                if self._depth > MAX_DEPTH:
                    raise _TooBig(
                        f"nesting too deep (more than {MAX_DEPTH} levels)",
                        f"more than {MAX_DEPTH} nested mappings or lists",
                        f"at most {MAX_DEPTH} levels",
                        line,
                    )
                raise _TooBig(
                    f"too many YAML nodes (more than {MAX_NODES:,})",
                    f"more than {MAX_NODES:,} values",
                    f"at most {MAX_NODES:,} values in one file",
                    line,
                )
            return yaml.composer.Composer.compose_node(self, parent, index)
        finally:
            self._depth -= 1


if getattr(yaml, "__with_libyaml__", False):
    from yaml._yaml import CParser as _Parser  # libyaml's scanner and parser (events only)

    class _Loader(
        _BoundedComposer, _Parser, yaml.constructor.SafeConstructor, yaml.resolver.Resolver
    ):
        """libyaml events, the bounded Python composer, safe construction, YAML 1.2 floats."""

        def __init__(self, stream) -> None:
            _Parser.__init__(self, stream)
            yaml.constructor.SafeConstructor.__init__(self)
            yaml.resolver.Resolver.__init__(self)
            self._init_bounds()

else:  # pragma: no cover - PyYAML built without libyaml

    class _Loader(
        yaml.reader.Reader,
        yaml.scanner.Scanner,
        yaml.parser.Parser,
        _BoundedComposer,
        yaml.constructor.SafeConstructor,
        yaml.resolver.Resolver,
    ):
        """Pure-Python events, the bounded composer, safe construction, YAML 1.2 floats."""

        def __init__(self, stream) -> None:
            yaml.reader.Reader.__init__(self, stream)
            yaml.scanner.Scanner.__init__(self)
            yaml.parser.Parser.__init__(self)
            yaml.constructor.SafeConstructor.__init__(self)
            yaml.resolver.Resolver.__init__(self)
            self._init_bounds()


_Loader.yaml_implicit_resolvers = {
    k: list(v) for k, v in yaml.SafeLoader.yaml_implicit_resolvers.items()
}
_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"),
)


def format_key_path(loc: Sequence[str | int]) -> str:
    """``('robots', 0, 'base', 'xyz')`` -> ``'robots[0].base.xyz'``."""
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += ("." if out else "") + str(part)
    return out


@dataclass(frozen=True)
class YamlDocument:
    """A parsed YAML document: ``data`` (plain dicts, lists, scalars) and its node tree."""

    data: object
    root: yaml.Node | None

    def line(self, loc: Sequence[str | int]) -> int | None:
        """1-based line of the deepest node on ``loc`` that exists in the file.

        For a key path ending in a mapping key, the line of the key itself.
        """
        node = self.root
        if node is None:
            return None
        line = node.start_mark.line + 1
        for part in loc:
            if isinstance(node, yaml.MappingNode):
                for key, value in node.value:
                    if isinstance(key, yaml.ScalarNode) and key.value == str(part):
                        line = key.start_mark.line + 1
                        node = value
                        break
                else:
                    return line
            elif isinstance(node, yaml.SequenceNode) and isinstance(part, int):
                if not 0 <= part < len(node.value):
                    return line
                node = node.value[part]
                line = node.start_mark.line + 1
            else:
                return line
        return line


def _children(node: yaml.Node) -> list[yaml.Node]:
    if isinstance(node, yaml.MappingNode):
        return [n for pair in node.value for n in pair]
    if isinstance(node, yaml.SequenceNode):
        return list(node.value)
    return []


def _cycle_issue(node: yaml.Node) -> Issue:
    """The issue for an alias met again inside its own anchor, at ``node``'s line."""
    return Issue(
        "",
        "a YAML alias refers to its own anchor (a cycle)",
        found="a recursive alias",
        expected="aliases to completed values only",
        line=node.start_mark.line + 1,
    )


def _expansion_issue(root: yaml.Node) -> Issue | None:
    """An issue when the tree, with every alias expanded, has more than :data:`MAX_NODES`
    nodes or contains a cycle (an alias inside its own anchor); else None.

    Iterative post-order walk over distinct nodes; each node's expanded size is computed
    once, so the work is linear in the composed tree however the aliases multiply."""
    size: dict[int, int] = {}
    on_path: set[int] = set()
    stack: list[tuple[yaml.Node, bool]] = [(root, False)]
    while stack:
        node, done = stack.pop()
        key = id(node)
        if done:
            on_path.discard(key)
            total = 1 + sum(size[id(c)] for c in _children(node))
            if total > MAX_NODES:
                return Issue(
                    "",
                    f"YAML aliases expand the document to more than {MAX_NODES:,} values "
                    "(an alias bomb?)",
                    found=f"an anchor expanding to more than {MAX_NODES:,} values",
                    expected=f"at most {MAX_NODES:,} values with every alias expanded",
                    line=node.start_mark.line + 1,
                )
            size[key] = total
            continue
        if key in size:
            continue
        if key in on_path:
            return _cycle_issue(node)
        on_path.add(key)
        stack.append((node, True))
        for child in _children(node):
            if id(child) not in size:
                if id(child) in on_path:
                    return _cycle_issue(child)
                stack.append((child, False))
    return None


def _duplicate_keys(
    node: yaml.Node, loc: tuple, issues: list[Issue], seen_nodes: set[int] | None = None
) -> None:
    """Duplicate keys in every distinct mapping (a mapping reached again through an alias is
    checked once, at its first key path)."""
    seen_nodes = set() if seen_nodes is None else seen_nodes
    if id(node) in seen_nodes:
        return
    seen_nodes.add(id(node))
    if isinstance(node, yaml.MappingNode):
        seen: dict[str, int] = {}
        for key, value in node.value:
            name = key.value if isinstance(key, yaml.ScalarNode) else None
            if name is not None:
                line = key.start_mark.line + 1
                if name in seen:
                    issues.append(
                        Issue(
                            format_key_path((*loc, name)),
                            f"key {name!r} given twice (first on line {seen[name]})",
                            found="a second value",
                            expected="each key once",
                            line=line,
                        )
                    )
                else:
                    seen[name] = line
            _duplicate_keys(value, (*loc, name if name is not None else "?"), issues, seen_nodes)
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            _duplicate_keys(item, (*loc, i), issues, seen_nodes)


def parse_yaml(text: str) -> tuple[YamlDocument, list[Issue]]:
    """Parse one YAML document. Returns the document and the issues found (syntax errors,
    duplicate keys, several documents); on a syntax error ``data`` is None."""
    try:
        loader = _Loader(text)
        try:
            root = loader.get_single_node()
            # without aliases the tree is its composed size (bounded above): nothing to expand
            bomb = _expansion_issue(root) if root is not None and loader._aliases else None
            if bomb is not None:
                return YamlDocument(None, None), [bomb]
            data = loader.construct_document(root) if root is not None else None
        finally:
            loader.dispose()
    except _TooBig as exc:
        message, found, expected, line = exc.args
        return YamlDocument(None, None), [Issue("", message, found, expected, line)]
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        problem = " ".join(str(s) for s in (exc.context, exc.problem) if s)
        return YamlDocument(None, None), [
            Issue(
                "",
                f"YAML syntax error: {problem or exc}",
                expected="valid YAML",
                line=(mark.line + 1) if mark is not None else None,
            )
        ]
    except yaml.YAMLError as exc:
        return YamlDocument(None, None), [Issue("", f"YAML error: {exc}", expected="valid YAML")]
    issues: list[Issue] = []
    if root is not None:
        _duplicate_keys(root, (), issues)
    return YamlDocument(data, root), issues
