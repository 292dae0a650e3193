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
from pydantic import ValidationError

from cara.errors import Issue, LayoutError
from cara.layout.checks import check_layout
from cara.layout.issues import render_value, validation_issues
from cara.layout.schema import FORMAT_VERSION, Layout
from cara.layout.yamlsource import format_key_path, parse_yaml

__all__ = ["LoadedLayout", "load_layout", "parse_layout", "MAX_LAYOUT_BYTES"]

#: A layout file larger than this is refused (a layout is a short hand-written file).
MAX_LAYOUT_BYTES = 4 * 1024 * 1024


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
    doc, issues = parse_yaml(text)
    if doc.root is None and not issues:
        issues = [Issue("", "empty file", "nothing", "a layout mapping starting with 'cara: 1'")]
    if issues:
        _raise(path, issues)
    if not isinstance(doc.data, dict):
        _raise(
            path,
            [
                Issue(
                    "",
                    "the document is not a mapping",
                    render_value(doc.data),
                    "a mapping of keys (cara, name, cell, robots, ...)",
                    doc.line(()),
                )
            ],
        )
    version = doc.data.get("cara", None)
    if "cara" in doc.data and (isinstance(version, bool) or version != FORMAT_VERSION):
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
        try:
            layout = Layout.model_validate(doc.data, context={"root": root})
        except ValidationError as exc:
            _raise(path, validation_issues(exc, doc))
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
    path = Path(os.path.abspath(path))
    try:
        if path.is_dir():
            _raise(path, [Issue("", "is a folder", str(path), "a layout file (.yaml)")])
        size = path.stat().st_size
        if size > MAX_LAYOUT_BYTES:
            _raise(
                path,
                [Issue("", "file too large", f"{size} bytes", f"at most {MAX_LAYOUT_BYTES} bytes")],
            )
        data = path.read_bytes()
    except FileNotFoundError:
        _raise(path, [Issue("", "file not found", str(path), "an existing layout file")])
    except OSError as exc:
        _raise(
            path,
            [Issue("", f"cannot read the file ({exc.strerror})", str(path), "a readable file")],
        )
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        _raise(path, [Issue("", f"not UTF-8 text (byte {exc.start})", None, "a UTF-8 YAML file")])
    loaded = parse_layout(text, path)
    sha = hashlib.sha256(data).hexdigest()
    return LoadedLayout(loaded.layout, loaded.path, loaded.root, sha, loaded.warnings)
