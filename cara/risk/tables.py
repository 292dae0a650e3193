"""Versioned standards tables shipped as data (``cara/data/standards/*.yaml``).

Every value in those files carries a verification mark (see ``shared/reference/standards.md``):
``V`` read in a public source, ``V2`` two sources agree, ``M`` from memory and **unverified**,
``C`` computed. Loaded tables are read-only (mappings are ``MappingProxyType``, lists tuples).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Any

from cara.io import load_yaml_data

__all__ = ["MARKS", "StandardTable", "Marked", "load_standard", "STANDARD_FILES", "marked"]

MARKS: tuple[str, ...] = ("V", "V2", "M", "C")

#: Table name -> file name under ``cara/data/standards``.
STANDARD_FILES: MappingProxyType = MappingProxyType(
    {
        "iso13849-1": "iso13849-1.yaml",
        "iso13849-1-pl": "iso13849-1-pl.yaml",
        "iec62061": "iec62061.yaml",
        "hrn": "hrn.yaml",
        "iso-ts-15066": "iso-ts-15066.yaml",
        "iso13854": "iso13854.yaml",
        "iso13855": "iso13855.yaml",
        "iso13857": "iso13857.yaml",
    }
)

_DATA_DIR = Path(__file__).resolve().parent.parent / "data" / "standards"


def _freeze(node: Any) -> Any:
    if isinstance(node, dict):
        return MappingProxyType({k: _freeze(v) for k, v in node.items()})
    if isinstance(node, list):
        return tuple(_freeze(v) for v in node)
    return node


@dataclass(frozen=True)
class StandardTable:
    """One standard's tables: ``id`` (e.g. ``"ISO 13855"``), ``edition`` (str, or the editions
    the file covers joined by ``/``), ``title``, ``data`` (the read-only file content)."""

    name: str
    id: str
    edition: str
    title: str
    data: MappingProxyType

    def __getitem__(self, key: str) -> Any:
        return self.data[key]


@dataclass(frozen=True)
class Marked:
    """A table value with its verification mark; ``unverified`` is True for ``M``."""

    value: Any
    mark: str

    @property
    def unverified(self) -> bool:
        return self.mark == "M"


def marked(node: Any, default_mark: str | None = None) -> Marked:
    """Read ``{value: x, mark: m}`` (or a bare value with ``default_mark``) as a :class:`Marked`."""
    if isinstance(node, MappingProxyType) and "value" in node:
        mark = node.get("mark", default_mark)
        value = node["value"]
    else:
        mark, value = default_mark, node
    if mark not in MARKS:
        raise ValueError(f"verification mark {mark!r} is not one of {MARKS}")
    return Marked(value, mark)


@functools.cache
def load_standard(name: str) -> StandardTable:
    """Load a standards table by name (one of :data:`STANDARD_FILES`); cached, read-only."""
    if name not in STANDARD_FILES:
        raise KeyError(f"unknown standards table {name!r}; known: {sorted(STANDARD_FILES)}")
    path = _DATA_DIR / STANDARD_FILES[name]
    with open(path, encoding="utf-8") as fh:
        raw = load_yaml_data(fh)
    edition = raw.get("edition") or "/".join(raw.get("editions", []))
    return StandardTable(name, raw["id"], str(edition), raw.get("title", ""), _freeze(raw))
