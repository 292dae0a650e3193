"""One output set: the three files of a run appear together or not at all.

Runs are killed (SIGKILL, a real process kill) at many points while they write over an earlier
run's folder; after every kill the folder must hold exactly one run's three files (byte for
byte those of run A or those of run B), never a mix and never a partial set."""

from __future__ import annotations

import hashlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from cara.io import write_file_set
from cara.pipeline import assess, write_outputs

ROOT = Path(__file__).resolve().parents[1]
UR5 = ROOT / "layouts" / "ur5_workbench.yaml"
NAMES = ("assessment.json", "zones.npz", "report.html")


def _outputs(folder: Path) -> list[str]:
    """The files of the run in ``folder``: the three above plus the scanner-field exports the
    run writes in the same set (everything but the engineer's notes)."""
    return sorted(p.name for p in folder.iterdir() if p.name != "notes.txt")


def _digests(folder: Path) -> dict[str, str]:
    return {n: hashlib.sha256((folder / n).read_bytes()).hexdigest() for n in _outputs(folder)}


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """Two real assessments (different resolutions, so every file differs) and the digests of
    the files each one writes."""
    a = assess(UR5, resolution=0.15)
    b = assess(UR5, resolution=0.2)
    ref = tmp_path_factory.mktemp("ref")
    digests = {}
    for key, result in (("A", a), ("B", b)):
        write_outputs(result, ref / key)
        digests[key] = _digests(ref / key)
    assert all(digests["A"][n] != digests["B"][n] for n in NAMES)
    return a, b, digests


def _which_run(folder: Path, digests) -> str:
    """'A' or 'B' when the folder holds exactly that run's three files; fails otherwise."""
    visible = _outputs(folder)
    assert set(NAMES) <= set(visible) and (folder / "notes.txt").is_file(), visible
    got = _digests(folder)
    matches = [k for k, d in digests.items() if d == got]
    assert len(matches) == 1, {
        n: [k for k, d in digests.items() if d.get(n) == got[n]] for n in got
    }
    assert (folder / "notes.txt").read_text() == "the engineer's notes\n"
    return matches[0]


def test_killed_writers_never_leave_a_mixed_set(runs, tmp_path):
    """Writer processes (forked, each alternating A and B in a loop) killed at seeded random
    moments, at least 30 and until kills have landed in both halves of the loop: the folder
    always holds one complete run, and the next write cleans up."""
    a, b, digests = runs
    out = tmp_path / "report"
    write_outputs(a, out)
    (out / "notes.txt").write_text("the engineer's notes\n")  # a file of the user's: kept
    rng = np.random.default_rng(14)
    seen = set()
    kills = 0
    # At least 30 kills, and on until both halves of the loop were hit (a loaded machine
    # can delay the writer so that the first kills all land in one half): at most 300.
    while kills < 30 or (seen != {"A", "B"} and kills < 300):
        delay = rng.uniform(0.0, 0.5)
        kills += 1
        pid = os.fork()
        if pid == 0:  # the writer: never returns into pytest
            try:
                while True:
                    write_outputs(b, out)
                    write_outputs(a, out)
            finally:
                os._exit(0)
        time.sleep(float(delay))
        os.kill(pid, signal.SIGKILL)
        _, status = os.waitpid(pid, 0)
        assert os.WIFSIGNALED(status) and os.WTERMSIG(status) == signal.SIGKILL
        seen.add(_which_run(out, digests))
    assert seen == {"A", "B"}  # the kills landed in both halves of the loop
    write_outputs(a, out)
    assert _which_run(out, digests) == "A"
    assert [p.name for p in tmp_path.iterdir()] == ["report"]  # no work folders left


def test_file_set_replaces_and_keeps_other_entries(tmp_path):
    out = tmp_path / "r"
    write_file_set(out, {"a.txt": b"1", "b.txt": b"1"})
    (out / "mine.txt").write_text("keep")
    (out / "sub").mkdir()
    (out / "sub" / "x").write_text("x")
    write_file_set(out, {"a.txt": b"2", "b.txt": b"2"})
    assert (out / "a.txt").read_bytes() == b"2" == (out / "b.txt").read_bytes()
    assert (out / "mine.txt").read_text() == "keep" and (out / "sub" / "x").read_text() == "x"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r"]


def test_owned_optional_files_of_an_earlier_run_are_not_carried_over(tmp_path):
    out = tmp_path / "r"
    write_file_set(out, {"a.txt": b"1", "report.pdf": b"old", "field_x.csv": b"old"})
    (out / "mine.txt").write_text("keep")
    write_file_set(out, {"a.txt": b"2"}, owned=("report.pdf", "field_*.csv"))
    assert sorted(p.name for p in out.iterdir()) == ["a.txt", "mine.txt"]
    assert (out / "a.txt").read_bytes() == b"2"


def test_assess_without_pdf_removes_an_earlier_report_pdf(tmp_path):
    from cara.pipeline import OPTIONAL_OUTPUTS

    out = tmp_path / "r"
    write_file_set(out, {"assessment.json": b"{}", "report.pdf": b"%PDF old"})
    write_file_set(out, {"assessment.json": b"{}"}, owned=OPTIONAL_OUTPUTS)
    assert not (out / "report.pdf").exists()


def test_stale_work_folders_of_dead_runs_are_removed(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True
    )
    dead = int(proc.stdout)
    stale = tmp_path / f".r.cara-{dead}-new-abc"
    stale.mkdir()
    alive = tmp_path / f".r.cara-{os.getppid()}-new-def"  # a live process's: untouched
    alive.mkdir()
    write_file_set(tmp_path / "r", {"a.txt": b"1"})
    assert not stale.exists() and alive.exists()


def _consistent(folder: Path) -> float:
    """The resolution of the one run whose three files the folder holds: the document's
    resolution is the grids' voxel size and its time stamp is the report's."""
    visible = _outputs(folder)
    assert set(NAMES) <= set(visible) and (folder / "notes.txt").is_file(), visible
    doc = json.loads((folder / "assessment.json").read_text())
    with np.load(folder / "zones.npz", allow_pickle=False) as z:
        voxel = float(z["voxel_size"])
    assert voxel == doc["assessment"]["resolution"]
    html = (folder / "report.html").read_text()
    assert f"generated {doc['generated']}" in html
    return voxel


@pytest.mark.slow
def test_killed_cara_assess_never_mixes_two_runs(tmp_path):
    """The real command, killed at 12 points over up to twice its run time (start-up,
    computing, writing) over an earlier run's folder; successive runs alternate two resolutions
    so that files of two runs would differ."""
    out = tmp_path / "report"
    argv = [sys.executable, "-m", "cara", "assess", str(UR5), "-o", str(out), "-q"]
    t0 = time.monotonic()
    subprocess.run([*argv, "--resolution", "0.1"], check=True, capture_output=True)
    duration = time.monotonic() - t0
    (out / "notes.txt").write_text("the engineer's notes\n")
    seen = {_consistent(out)}
    for i, frac in enumerate(np.linspace(0.2, 2.0, 12)):
        res = ("0.12", "0.1")[i % 2]
        proc = subprocess.Popen(
            [*argv, "--resolution", res], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
        )
        time.sleep(frac * duration)
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        seen.add(_consistent(out))
        time.sleep(1.0)  # the next run's time stamp differs
    # (which kills landed after a finished run depends on the machine's load: not asserted)
    subprocess.run([*argv, "--resolution", "0.12"], check=True, capture_output=True)
    assert _consistent(out) == 0.12 and (out / "notes.txt").is_file()
    assert seen <= {0.1, 0.12}
