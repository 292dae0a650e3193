"""One hierarchy of user-facing errors.

Every error cara raises for bad input is a :class:`CaraError`. The CLI prints
``str(error)`` (one clear message naming the file, the key path, what was found
and what was expected) and exits with code 2, without a traceback.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

__all__ = [
    "CaraError",
    "LayoutError",
    "ModelLoadError",
    "GeometryError",
    "RuleError",
    "ScenarioError",
    "ConfigError",
    "Issue",
]


@dataclass(frozen=True)
class Issue:
    """One problem found in an input file.

    key_path : str
        Where in the document, e.g. ``robots[0].base.xyz`` ('' for the whole file).
    message : str
        What is wrong.
    found, expected : str | None
        A short rendering of the bad value and of what would have been accepted.
    line : int | None
        1-based line in the file, where the parser knows it.
    """

    key_path: str
    message: str
    found: str | None = None
    expected: str | None = None
    line: int | None = None

    def render(self, file: str | Path | None) -> str:
        parts = [str(file) + (f":{self.line}" if self.line is not None else "")] if file else []
        if self.key_path:
            parts.append(self.key_path)  # a command-line option (--fail-on) needs no file
        text = ": ".join([*parts, self.message]) if parts else f"<input>: {self.message}"
        if self.found is not None:
            text += f"; found {self.found}"
        if self.expected is not None:
            text += f"; expected {self.expected}"
        return text


@dataclass
class CaraError(Exception):
    """Base class of cara's user-facing errors (bad input, not bugs).

    Either give ``issues`` (several problems in one file) or the fields of one.
    """

    message: str = ""
    file: str | Path | None = None
    key_path: str = ""
    found: str | None = None
    expected: str | None = None
    line: int | None = None
    issues: list[Issue] = field(default_factory=list)

    def __post_init__(self) -> None:
        if not self.issues:
            self.issues = [Issue(self.key_path, self.message, self.found, self.expected, self.line)]
        super().__init__(str(self))

    def __str__(self) -> str:
        lines = [issue.render(self.file) for issue in self.issues]
        if len(lines) == 1:
            return lines[0]
        return f"{len(lines)} problems:\n" + "\n".join("  " + s for s in lines)


class LayoutError(CaraError):
    """A layout file is invalid."""


class ModelLoadError(CaraError):
    """A robot model (built-in, URDF or MJCF) cannot be loaded."""


class GeometryError(CaraError):
    """A geometric input cannot be processed (empty mesh, degenerate polygon...)."""


class RuleError(CaraError):
    """A rule file is invalid."""


class ScenarioError(CaraError):
    """A scenario configuration or request is invalid."""


class ConfigError(CaraError):
    """A training, sweep or other configuration file is invalid."""
