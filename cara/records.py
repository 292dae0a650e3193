"""JSON-ready dicts of cara's frozen result records (the entries of ``assessment.json``).

A :class:`Record`'s ``to_dict()`` is :func:`record_dict`: its dataclass fields in declaration order
(the field order is the key order of the document), each value made plain by :func:`plain`.
A record whose document entry renames or adds a key changes only that key.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

__all__ = ["Record", "plain", "record_dict"]


def plain(value: Any) -> Any:
    """``value`` as JSON-ready data: a record (a dataclass with ``to_dict``) as its dict, a
    mapping as a dict, a tuple or list as a list (both recursively); anything else as is."""
    if dataclasses.is_dataclass(value) and hasattr(value, "to_dict"):
        return value.to_dict()
    if isinstance(value, Mapping):
        return {k: plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    return value


def record_dict(record: Any) -> dict[str, Any]:
    """``{field name: plain(value)}`` of the frozen dataclass ``record``, in field order."""
    return {f.name: plain(getattr(record, f.name)) for f in dataclasses.fields(record)}


class Record:
    """Base of a frozen dataclass record whose document entry is its fields:
    ``to_dict()`` is :func:`record_dict` (a subclass overrides it to rename or add keys)."""

    __slots__ = ()

    def to_dict(self) -> dict[str, Any]:
        return record_dict(self)
