"""Escaping of document content for HTML text, attributes and ``<script>`` blocks.

Everything that reaches report.html from an assessment document goes through :func:`text`
(element content and attribute values) or :func:`script_json` (data for the viewer).
"""

from __future__ import annotations

import html
import json

__all__ = ["text", "script_json"]

_SCRIPT_ESCAPES = {
    ord("<"): "\\u003c",
    ord(">"): "\\u003e",
    ord("&"): "\\u0026",
    0x2028: "\\u2028",
    0x2029: "\\u2029",
}


def text(value: object) -> str:
    """``value`` as HTML-escaped text, safe in element content and quoted attributes.

    ``None`` renders as an empty string; floats keep Python's shortest repr.
    """
    if value is None:
        return ""
    return html.escape(str(value), quote=True)


def script_json(obj: object) -> str:
    """JSON for a ``<script type="application/json">`` block that cannot break out of it.

    ``<``, ``>``, ``&``, U+2028 and U+2029 become ``\\uXXXX`` escapes, so ``</script>`` or
    ``<!--`` in the data stays inside the string.
    """
    return json.dumps(obj, ensure_ascii=False, allow_nan=False, separators=(",", ":")).translate(
        _SCRIPT_ESCAPES
    )
