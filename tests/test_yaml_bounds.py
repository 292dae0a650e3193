"""Bounded YAML parsing: alias bombs, cycles, deep nesting and huge documents are refused
(exit 2, one message with the line) without expanding them."""

from __future__ import annotations

import subprocess
import sys

import pytest

from cara.cli import main
from cara.config.yamlsource import MAX_DEPTH, MAX_NODES, parse_yaml


def _bomb(levels: int = 9) -> str:
    lines = ["cara: 1", 'l0: &l0 ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]']
    for k in range(1, levels):
        lines.append(f"l{k}: &l{k} [" + ", ".join([f"*l{k - 1}"] * 9) + "]")
    return "\n".join(lines) + "\n"


def test_billion_laughs_is_refused_at_the_anchor_that_passes_the_limit():
    doc, issues = parse_yaml(_bomb())
    assert doc.data is None and len(issues) == 1
    # expanded sizes 10, 91, 820, 7,381, 66,430: level 4 (line 6) is the first over 50,000
    assert issues[0].line == 6
    assert "alias" in issues[0].message and f"{MAX_NODES:,}" in issues[0].message


def test_aliases_below_the_limit_are_fine():
    doc, issues = parse_yaml(_bomb(levels=3))
    assert issues == []
    assert len(doc.data["l2"]) == 9 and doc.data["l2"][0][0] == ["lol"] * 9


def test_a_recursive_alias_is_a_cycle():
    doc, issues = parse_yaml("cara: 1\na: &a [1, *a]\n")
    assert doc.data is None and "cycle" in issues[0].message and issues[0].line == 2


@pytest.mark.parametrize("depth, ok", [(MAX_DEPTH - 1, True), (MAX_DEPTH + 1, False)])
def test_nesting_limit(depth, ok):
    # the document mapping is level 1, its value the next ones
    doc, issues = parse_yaml("x: " + "[" * depth + "]" * depth + "\n")
    assert (issues == []) == ok
    if not ok:
        assert "nesting too deep" in issues[0].message


def test_node_count_limit():
    n = MAX_NODES + 10
    doc, issues = parse_yaml("x: [" + ", ".join(["0"] * n) + "]\n")
    assert doc.data is None and "too many YAML nodes" in issues[0].message
    doc, issues = parse_yaml("x: [" + ", ".join(["0"] * (MAX_NODES - 10)) + "]\n")
    assert issues == [] and len(doc.data["x"]) == MAX_NODES - 10


def test_duplicate_key_inside_an_aliased_mapping_is_reported_once():
    doc, issues = parse_yaml("a: &a {k: 1, k: 2}\nb: [*a, *a, *a]\n")
    assert [i.key_path for i in issues] == ["a.k"]


@pytest.mark.parametrize("command", ["check", "assess"])
def test_cli_refuses_a_bomb_with_exit_2(tmp_path, capsys, command):
    path = tmp_path / "bomb.yaml"
    path.write_text(_bomb(12))
    out = tmp_path / "out"
    argv = [command, str(path)] + (["-o", str(out)] if command == "assess" else [])
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert f"{path}:6" in err and "alias bomb" in err and "Traceback" not in err
    assert not out.exists()


def test_bomb_refused_by_a_real_process(tmp_path):
    path = tmp_path / "bomb.yaml"
    path.write_text(_bomb(12))
    proc = subprocess.run(
        [sys.executable, "-m", "cara", "check", str(path)],
        capture_output=True,
        text=True,
        timeout=60,  # a bound, not a timing: unbounded expansion would never end
    )
    assert proc.returncode == 2 and "alias bomb" in proc.stderr
