"""The one reader of cara's configuration files: layouts (``cara.layout``), scenario strategies
(``scenarios/*.yaml``), training configs and sweeps (``training/*.yaml``) and rule files.

Every file goes through the same stages, each naming the file, the key path, the line, what
was found and what was expected (:class:`cara.errors.Issue`) in the caller's error class:

1. :func:`read_config_text`: exists, is a file, at most :data:`MAX_CONFIG_BYTES`, UTF-8;
2. :func:`parse_config_text`: YAML (:mod:`cara.config.yamlsource`: syntax, duplicate keys,
   bounded aliases and nesting, ``1e-3`` a number), every issue at once;
3. :func:`require_mapping`: the document is one mapping;
4. :func:`validate_model`: a pydantic model (fields may be frozen dataclasses), every
   validation error translated by :func:`cara.config.issues.validation_issues`.

:func:`load_yaml_model` chains the four. A reader with more stages (the layout's version key
and geometry checks, the rule file's expressions) calls the stages it needs.
"""

from __future__ import annotations

import os
import re
from pathlib import Path
from typing import Any, TypeVar

from pydantic import BaseModel, ValidationError

from cara.config.issues import render_value, validation_issues
from cara.config.yamlsource import YamlDocument, format_key_path, parse_yaml
from cara.errors import CaraError, Issue

__all__ = [
    "MAX_CONFIG_BYTES",
    "config_error",
    "format_key_path",
    "parse_key_path",
    "read_config_text",
    "parse_config_text",
    "read_yaml_document",
    "require_mapping",
    "validate_model",
    "load_yaml_model",
    "render_value",
    "YamlDocument",
]

#: A configuration file larger than this is refused (they are short hand-written files).
MAX_CONFIG_BYTES = 4 * 1024 * 1024

M = TypeVar("M", bound=BaseModel)


def parse_key_path(key_path: str) -> tuple[str | int, ...]:
    """``'robots[0].base.xyz'`` -> ``('robots', 0, 'base', 'xyz')`` (inverse of
    :func:`format_key_path`)."""
    out: list[str | int] = []
    for name, index in re.findall(r"([^.\[\]]+)|\[(\d+)\]", key_path):
        out.append(int(index) if index else name)
    return tuple(out)


def config_error(
    error: type[CaraError], file: Path | str | None, what: str, issues: list[Issue]
) -> CaraError:
    """One ``error`` for ``issues`` in ``file`` (a single issue also fills the error's own
    ``key_path``, ``line``, ``found`` and ``expected``)."""
    file = None if file is None else str(file)
    if len(issues) == 1:
        i = issues[0]
        return error(i.message, file, i.key_path, i.found, i.expected, i.line)
    return error(f"invalid {what}", file=file, issues=issues)


def _fail(error: type[CaraError], path: Path | str, what: str, issues: list[Issue]):
    raise config_error(error, path, what, issues)


def read_config_text(
    path: str | Path, error: type[CaraError], *, what: str = "configuration file"
) -> tuple[Path, bytes, str]:
    """``(absolute path, bytes, text)`` of a configuration file; ``error`` (file missing, a
    folder, unreadable, larger than :data:`MAX_CONFIG_BYTES`, not UTF-8)."""
    path = Path(os.path.abspath(path))
    try:
        if path.is_dir():
            _fail(error, path, what, [Issue("", "is a folder", str(path), f"a {what} (.yaml)")])
        size = path.stat().st_size
        if size > MAX_CONFIG_BYTES:
            _fail(
                error,
                path,
                what,
                [Issue("", "file too large", f"{size} bytes", f"at most {MAX_CONFIG_BYTES} bytes")],
            )
        data = path.read_bytes()
    except FileNotFoundError:
        _fail(error, path, what, [Issue("", "file not found", str(path), f"an existing {what}")])
    except OSError as exc:
        _fail(
            error,
            path,
            what,
            [Issue("", f"cannot read the file ({exc.strerror})", str(path), "a readable file")],
        )
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        _fail(
            error,
            path,
            what,
            [Issue("", f"not UTF-8 text (byte {exc.start})", None, "a UTF-8 YAML file")],
        )
    return path, data, text


def parse_config_text(
    text: str, path: str | Path, error: type[CaraError], *, what: str = "configuration file"
) -> YamlDocument:
    """The YAML document of ``text`` (read from ``path``); ``error`` listing every syntax,
    duplicate-key and size issue. An empty file gives ``data`` None."""
    doc, issues = parse_yaml(text)
    if issues:
        _fail(error, path, what, issues)
    return doc


def read_yaml_document(
    path: str | Path, error: type[CaraError], *, what: str = "configuration file"
) -> tuple[Path, YamlDocument]:
    """:func:`read_config_text` then :func:`parse_config_text`: ``(absolute path, document)``."""
    path, _, text = read_config_text(path, error, what=what)
    return path, parse_config_text(text, path, error, what=what)


def require_mapping(
    data: Any,
    path: str | Path | None,
    error: type[CaraError],
    *,
    expected: str,
    what: str = "configuration file",
    doc: YamlDocument | None = None,
    empty_ok: bool = False,
) -> dict:
    """``data`` (a file's document, ``doc`` the YAML it came from) when it is a mapping (``{}``
    for an empty file where ``empty_ok``), else ``error`` naming what was found, the line and
    ``expected``."""
    if data is None and empty_ok:
        return {}
    if isinstance(data, dict):
        return data
    if data is None and doc is not None and doc.root is None:
        issue = Issue("", "empty file", "nothing", expected)
    else:
        line = doc.line(()) if doc is not None else None
        issue = Issue("", "the document is not a mapping", render_value(data), expected, line)
    raise config_error(error, path, what, [issue])


def validate_model(
    data: Any,
    model: type[M],
    error: type[CaraError],
    *,
    file: str | Path | None = None,
    doc: YamlDocument | None = None,
    context: dict | None = None,
    what: str = "configuration file",
) -> M:
    """``model.model_validate(data)``; ``error`` listing every issue with its key path (and
    line, given the ``doc`` that ``data`` came from)."""
    try:
        return model.model_validate(data, context=context)
    except ValidationError as exc:
        issues = validation_issues(exc, doc if doc is not None else YamlDocument(data, None), model)
        raise config_error(error, file, what, issues) from None


def load_yaml_model(
    path: str | Path,
    model: type[M],
    error: type[CaraError],
    *,
    context: dict | None = None,
    what: str = "configuration file",
    expected: str = "a YAML mapping",
    empty_ok: bool = False,
) -> M:
    """Read the YAML file at ``path`` and validate it as ``model``; every problem is one
    ``error`` naming the file, key path, line, what was found and what was expected."""
    path, doc = read_yaml_document(path, error, what=what)
    data = require_mapping(
        doc.data, path, error, expected=expected, what=what, doc=doc, empty_ok=empty_ok
    )
    return validate_model(data, model, error, file=path, doc=doc, context=context, what=what)
