"""Read ``layout.yaml`` into a validated, frozen :class:`LoadedLayout`.

Stages, each collecting every issue it finds before stopping: bytes (exists, UTF-8, size),
YAML (syntax, duplicate keys, one mapping), format version, the schema (pydantic), then the
cross-field, file and geometry checks of :mod:`cara.layout.checks`. Any error raises one
:class:`~cara.errors.LayoutError` listing all issues with key path, line, found, expected.
"""

from __future__ import annotations

import hashlib
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cara.config import (
    MAX_CONFIG_BYTES,
    format_key_path,
    parse_config_text,
    read_config_text,
    render_value,
    require_mapping,
    validate_model,
)
from cara.errors import Issue, LayoutError
from cara.layout.checks import check_layout
from cara.layout.schema import FORMAT_VERSION, Layout

__all__ = ["LoadedLayout", "load_layout", "parse_layout", "MAX_LAYOUT_BYTES"]

#: A layout file larger than this is refused (a layout is a short hand-written file).
MAX_LAYOUT_BYTES = MAX_CONFIG_BYTES


@dataclass(frozen=True)
class LoadedLayout:
    """A validated layout and where it came from.

    layout : the frozen model; its file paths are absolute (resolved against ``root``).
    path : absolute path of the layout file.
    root : absolute folder of the layout file (relative paths resolve against it).
    sha256 : hex digest of the file bytes.
    warnings : legal but suspicious things, each ``"key.path (line N): message"``.
    """

    layout: Layout
    path: Path
    root: Path
    sha256: str
    warnings: tuple[str, ...]


def _raise(path: Path | str, issues: list[Issue]) -> None:
    raise LayoutError(f"invalid layout {path}", file=str(path), issues=issues)


def parse_layout(text: str, path: str | Path) -> LoadedLayout:
    """Validate layout ``text`` as if read from ``path`` (which sets the root for relative
    file paths and names the file in messages; the file itself is not read).

    Raises :class:`LayoutError` listing every issue.
    """
    path = Path(os.path.abspath(path))
    root = path.parent
    doc = parse_config_text(text, path, LayoutError, what="layout")
    data = require_mapping(
        doc.data,
        path,
        LayoutError,
        what="layout",
        doc=doc,
        expected="a layout mapping starting with 'cara: 1'"
        if doc.root is None
        else "a mapping of keys (cara, name, cell, robots, ...)",
    )
    version = data.get("cara", None)
    if "cara" in data and (isinstance(version, bool) or version != FORMAT_VERSION):
        _raise(
            path,
            [
                Issue(
                    "cara",
                    "unsupported layout format version",
                    render_value(version),
                    f"{FORMAT_VERSION} (this cara reads layout format {FORMAT_VERSION})",
                    doc.line(("cara",)),
                )
            ],
        )
    # Extreme (finite) coordinates such as 1e300 overflow inside shapely's polygon checks; the
    # checks still decide (such a layout is refused or warned about), so numpy's overflow
    # warnings would only print noise before the message.
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        layout = validate_model(
            data, Layout, LayoutError, file=path, doc=doc, context={"root": root}, what="layout"
        )
        findings = check_layout(layout, root)
    errors = [
        Issue(format_key_path(f.loc), f.message, f.found, f.expected, doc.line(f.loc))
        for f in findings
        if f.error
    ]
    if errors:
        _raise(path, errors)
    warnings = []
    for f in findings:
        if not f.error:
            line = doc.line(f.loc)
            where = format_key_path(f.loc) + (f" (line {line})" if line is not None else "")
            warnings.append(f"{where}: {f.message}")
    sha = hashlib.sha256(text.encode("utf-8")).hexdigest()
    return LoadedLayout(layout, path, root, sha, tuple(warnings))


def load_layout(path: str | Path) -> LoadedLayout:
    """Read and validate the layout file at ``path``.

    Raises :class:`LayoutError` (file missing, unreadable, not UTF-8, too large, or invalid).
    ``sha256`` is of the file's bytes.
    """
    path, data, text = read_config_text(path, LayoutError, what="layout file")
    loaded = parse_layout(text, path)
    sha = hashlib.sha256(data).hexdigest()
    return LoadedLayout(loaded.layout, loaded.path, loaded.root, sha, loaded.warnings)
