"""The import structure of cara.envs and cara.scenarios, read from the source (ast): no import
cycles (imports inside functions included), and one run-time seam to MuJoCo."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

CARA = Path(__file__).resolve().parents[1] / "cara"


def _modules(root: Path) -> dict[str, Path]:
    out = {}
    for path in root.rglob("*.py"):
        parts = list(path.relative_to(root.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


def _imports(path: Path, known: dict[str, Path]) -> set[str]:
    """cara modules ``path`` imports anywhere in its body (top level or in functions): for
    ``from a.b import c`` the module ``a.b.c`` if it exists, else ``a.b``."""

    def resolve(name: str) -> str | None:
        while name and name not in known:
            name = name.rpartition(".")[0]
        return name or None

    out = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names = [f"{node.module}.{a.name}" for a in node.names]
        else:
            continue
        out.update(t for t in map(resolve, names) if t)
    return out


def import_cycles(root: Path = CARA) -> list[list[str]]:
    """Strongly connected components (more than one module) of the import graph of the
    package at ``root``."""
    known = _modules(root)
    graph = {m: _imports(p, known) - {m} for m, p in known.items()}
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    comps: list[list[str]] = []

    def visit(v: str) -> None:  # Tarjan
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                comps.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return comps


def test_cycle_finder_sees_a_late_import_cycle(tmp_path):
    pkg = tmp_path / "cara"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "a.py").write_text("from cara.b import f\n")
    (pkg / "b.py").write_text("def f():\n    from cara import a\n    return a\n")
    (pkg / "c.py").write_text("import cara.a\n")
    assert import_cycles(pkg) == [["cara.a", "cara.b"]]


@pytest.mark.parametrize("package", ["cara.envs", "cara.scenarios"])
def test_no_import_cycles(package):
    touching = [c for c in import_cycles() if any(m.startswith(package) for m in c)]
    assert touching == []


def test_mujoco_is_imported_by_the_envs_build_and_run_time_modules_only():
    # cara.envs.sim: the run time (data, sync, kinematics, IK, contacts, distances, render; the
    # envs, the winnability check, the planner's arm model and the shield run on it);
    # cara.envs.scene: the build (the robot file as an MjSpec, the cell composed around it).
    users = {
        path.relative_to(CARA).as_posix()
        for path in CARA.rglob("*.py")
        if any(
            (isinstance(n, ast.Import) and any(a.name.split(".")[0] == "mujoco" for a in n.names))
            or (isinstance(n, ast.ImportFrom) and (n.module or "").split(".")[0] == "mujoco")
            for n in ast.walk(ast.parse(path.read_text(encoding="utf-8")))
        )
    }
    assert users == {"envs/sim.py", "envs/scene.py"}, users
