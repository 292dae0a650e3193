"""The kinds a layout names, shared by the layout schema and the fact records (names only).

:mod:`cara.layout.schema` turns them into the ``Literal`` types of ``layout.yaml``
(``objects[].kind``, ``robots[].tool.edges``, ``safety.devices[].kind``, the contract of
``docs/layout-format.md``); :mod:`cara.rules.facts` checks its records against the same tuples,
so that the rule side needs no import of the layout's pydantic models.
"""

from __future__ import annotations

__all__ = ["OBJECT_KINDS", "EDGE_KINDS", "DEVICE_KINDS"]

#: Fixed objects of a cell (``objects[].kind``).
OBJECT_KINDS: tuple[str, ...] = ("table", "fixture", "machine", "wall", "fence", "box")
#: Contact shape of a tool for the ISO/TS 15066 pressure check (``robots[].tool.edges``).
EDGE_KINDS: tuple[str, ...] = ("blunt", "edged", "pointed")
#: Safety-device kinds (``safety.devices[].kind``).
DEVICE_KINDS: tuple[str, ...] = (
    "laser_scanner",
    "light_curtain",
    "light_beam",
    "pressure_mat",
    "interlocked_guard",
    "fence",
    "enabling_device",
    "emergency_stop",
    "two_hand_control",
)
