"""cara: computer-aided risk assessment of human-robot collaboration cells.

The assessment part (``cara.layout``, ``cara.robots``, ``cara.geometry``, ``cara.access``,
``cara.hazards``, ``cara.rules``, ``cara.risk``, ``cara.measures``, ``cara.report``) never
imports torch. Heavy modules are imported lazily.
"""

from __future__ import annotations

from cara.version import __version__

__all__ = ["__version__", "assess", "load_layout"]


def __getattr__(name: str):
    # Lazy top-level API so that `import cara` stays cheap.
    if name == "assess":
        from cara.pipeline import assess

        return assess
    if name == "load_layout":
        from cara.layout import load_layout

        return load_layout
    raise AttributeError(f"module 'cara' has no attribute {name!r}")
