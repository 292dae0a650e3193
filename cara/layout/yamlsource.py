"""YAML text -> plain data plus a map from key paths to line numbers.

Only :mod:`cara.layout` reads YAML. The text is composed once into PyYAML's node tree (which
keeps each node's start mark) and constructed from that tree, so line numbers and data come
from the same parse. Safe loading only: no Python objects are ever constructed.

Two departures from bare ``yaml.safe_load``, both on the side of catching typos:
- a mapping with the same key twice is an error (PyYAML silently keeps the last one);
- ``1e-3`` and ``2E5`` are numbers (YAML 1.2), not strings as in YAML 1.1.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass

import yaml

from cara.errors import Issue

__all__ = ["YamlDocument", "parse_yaml", "format_key_path"]


class _Loader(yaml.SafeLoader):
    """SafeLoader with YAML 1.2 floats; a private subclass so SafeLoader stays untouched."""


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


def _duplicate_keys(node: yaml.Node, loc: tuple, issues: list[Issue]) -> None:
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
            _duplicate_keys(value, (*loc, name if name is not None else "?"), issues)
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            _duplicate_keys(item, (*loc, i), issues)


def parse_yaml(text: str) -> tuple[YamlDocument, list[Issue]]:
    """Parse one YAML document. Returns the document and the issues found (syntax errors,
    duplicate keys, several documents); on a syntax error ``data`` is None."""
    try:
        loader = _Loader(text)
        try:
            root = loader.get_single_node()
            data = loader.construct_document(root) if root is not None else None
        finally:
            loader.dispose()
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
