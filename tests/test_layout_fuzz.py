"""Property-based fuzzing of the layout (issue #14): mutated copies of the UR5 workbench
(deleted keys, wrong types, extreme and non-finite values, huge lists, deep nesting, long
text, unit mix-ups) must give exit 0 or 2 only: never a traceback or an internal error, in
bounded time, and nothing written on refusal.

The default run (CI) draws 300 examples with a fixed seed (``derandomize``): each runs
``cara check`` and ``cara assess --max-memory 1M`` in-process. The second must refuse
every example (before any geometry: it is the memory check or an earlier one), with exactly
the message ``cara check`` printed when that refused (one validation path), and write
nothing. The slow variant runs the full assessment on numeric mutations at 0.25 m.
"""

from __future__ import annotations

import contextlib
import copy
import io
import itertools
import math
import shutil
import signal
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from cara.cli import main
from cara.config.yamlsource import parse_yaml

ROOT = Path(__file__).resolve().parents[1]
UR5 = ROOT / "layouts" / "ur5_workbench.yaml"
BASE = parse_yaml(UR5.read_text(encoding="utf-8"))[0].data
#: A bound against hangs (seconds per example), far above the ~0.3 s an example takes.
HANG_S = 60


def _paths(obj, prefix=()):
    yield prefix
    if isinstance(obj, dict):
        for k, v in obj.items():
            yield from _paths(v, (*prefix, k))
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            yield from _paths(v, (*prefix, i))


def _get(doc, path):
    for p in path:
        doc = doc[p]
    return doc


def _scale(v, f):
    if isinstance(v, bool):
        return v
    if isinstance(v, (int, float)):
        return v * f
    if isinstance(v, list):
        return [_scale(x, f) for x in v]
    if isinstance(v, dict):
        return {k: _scale(x, f) for k, x in v.items()}
    return v


WRONG = st.one_of(
    st.text(max_size=12),
    st.booleans(),
    st.none(),
    st.lists(st.integers(-5, 5), max_size=4),
    st.dictionaries(st.sampled_from(["x", "id", "box", "size"]), st.integers(-2, 2), max_size=2),
    st.integers(-(2**70), 2**70),
)
EXTREME = st.sampled_from([0, -1, 1e-300, 1e-9, 1e9, 1e300, -1e300, 2**63, -(2**63), 1e-3])
NONFINITE = st.sampled_from([math.nan, math.inf, -math.inf])


@st.composite
def mutated_layouts(draw, kinds=None):
    """(layout dict, description of the mutations)."""
    doc = copy.deepcopy(BASE)
    done = []
    kinds = kinds or [
        "delete",
        "wrong_type",
        "extreme",
        "nonfinite",
        "huge_list",
        "deep",
        "long_text",
        "scale",
    ]
    for _ in range(draw(st.integers(1, 3))):
        paths = list(itertools.islice(_paths(doc), 1, 5001))  # (bounded: huge lists)
        if not paths:
            break
        path = draw(st.sampled_from(paths))
        kind = draw(st.sampled_from(kinds))
        parent, key = _get(doc, path[:-1]), path[-1]
        old = parent[key]
        if kind == "delete":
            del parent[key]
        elif kind == "wrong_type":
            parent[key] = draw(WRONG)
        elif kind == "extreme":
            parent[key] = draw(EXTREME)
        elif kind == "nonfinite":
            parent[key] = draw(NONFINITE)
        elif kind == "huge_list":
            n = draw(st.sampled_from([500, 5000, 20000, 60000]))
            item = draw(st.sampled_from([0.5, [0.0, 1.0], "x"]))  # small: the file stays small
            parent[key] = [copy.deepcopy(item) for _ in range(n)] if n <= 5000 else [item] * n
        elif kind == "deep":
            v = old
            for _ in range(draw(st.sampled_from([10, 40, 70, 200]))):
                v = [v] if draw(st.booleans()) else {"k": v}
            parent[key] = v
        elif kind == "long_text":
            parent[key] = "x" * draw(st.sampled_from([65, 1000, 100_000]))
        elif kind == "scale":
            parent[key] = _scale(old, draw(st.sampled_from([1000.0, 0.001, -1.0])))
        done.append(f"{kind} at {list(path)}")
    return doc, done


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    root = tmp_path_factory.mktemp("fuzz")
    shutil.copytree(UR5.parent / "meshes", root / "meshes")
    return root


class _Hang(Exception):
    pass


@contextlib.contextmanager
def _bounded(seconds: int):
    def on_alarm(signum, frame):
        raise _Hang(f"no answer within {seconds} s")

    old = signal.signal(signal.SIGALRM, on_alarm)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


def _run(argv) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with _bounded(HANG_S), contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = main(argv)
    return rc, out.getvalue(), err.getvalue()


def _write(folder: Path, doc) -> Path:
    path = folder / "layout.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False, allow_unicode=True), encoding="utf-8")
    return path


def _refusal_ok(rc: int, err: str, what) -> None:
    assert rc in (0, 2), (rc, err, what)
    assert "Traceback" not in err and "internal error" not in err, (err, what)
    if rc == 2:
        assert err.startswith("error: ") and err.endswith("\n"), (err, what)


@settings(
    max_examples=300,
    derandomize=True,
    deadline=None,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
@given(case=mutated_layouts())
def test_mutated_layouts_are_assessed_or_refused_cleanly(folder, case):
    doc, what = case
    path = _write(folder, doc)
    rc, _, err = _run(["check", str(path)])
    _refusal_ok(rc, err, what)
    out = folder / "out"
    rc2, _, err2 = _run(["assess", str(path), "-o", str(out), "-q", "--max-memory", "1M"])
    assert rc2 == 2 and not out.exists(), (rc2, err2, what)
    _refusal_ok(rc2, err2, what)
    if rc == 2 and "would not fit in memory" not in err:
        assert err2 == err, what  # the same checks, in the same order, the same message
    else:
        assert "would not fit in memory" in err2 and "limit 1 MiB, --max-memory" in err2


@pytest.mark.slow
@settings(max_examples=25, derandomize=True, deadline=None, database=None)
@given(case=mutated_layouts(kinds=["extreme", "nonfinite", "scale", "delete"]))
def test_mutated_layouts_full_assessment(folder, case):
    doc, what = case
    path = _write(folder, doc)
    out = folder / "full"
    shutil.rmtree(out, ignore_errors=True)
    rc, _, err = _run(["assess", str(path), "-o", str(out), "-q", "--resolution", "0.25"])
    _refusal_ok(rc, err, what)
    if rc == 2:
        assert not out.exists(), what
    else:
        names = {p.name for p in out.iterdir()}
        assert {"assessment.json", "report.html", "zones.npz"} <= names, names
