"""The import structure of the whole of cara, read from the source (ast): no import cycles,
imports inside functions included (the finder of tests/test_envs_imports.py, on every module);
cara's version is the package's."""

from __future__ import annotations

import re
from pathlib import Path

from test_envs_imports import import_cycles

import cara

ROOT = Path(__file__).resolve().parents[1]


def test_cara_has_no_import_cycles():
    assert import_cycles(ROOT / "cara") == []


def test_version_is_the_package_version():
    text = (ROOT / "pyproject.toml").read_text(encoding="utf-8")
    assert re.search(r'^version = "([^"]+)"', text, re.M).group(1) == cara.__version__
