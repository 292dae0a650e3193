"""Exit codes, argument validation before work, the memory limit, and `cara check` running
every check `cara assess` runs before geometry (one validation path: cara.preflight)."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from cara.cli import main
from cara.preflight import (
    BYTES_PER_CELL,
    BYTES_PER_CELL_PER_ROBOT,
    FIXED_BYTES,
    estimate_memory,
    parse_memory,
    prepare,
)

ROOT = Path(__file__).resolve().parents[1]
UR5 = ROOT / "layouts" / "ur5_workbench.yaml"
HELDOUT = ROOT / "tests" / "data" / "heldout"


def _assess(tmp_path, *extra):
    out = tmp_path / "out"
    return out, ["assess", str(UR5), "-o", str(out), "-q", *extra]


# ----------------------------------------------------------------------------- exit codes


def test_internal_error_is_exit_3_with_one_line(monkeypatch, capsys, tmp_path):
    import cara.commands.check as check

    def broken(args):
        raise RuntimeError("boom\nsecond line")

    monkeypatch.setattr(check, "run", broken)
    assert main(["check", str(UR5)]) == 3
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert err.startswith("internal error in cara") and "RuntimeError: boom second line" in err
    assert "report" in err and "--debug" in err
    with pytest.raises(RuntimeError, match="boom"):
        main(["--debug", "check", str(UR5)])
    with pytest.raises(RuntimeError, match="boom"):
        main(["check", str(UR5), "--debug"])


def test_bad_arguments_are_exit_2(capsys, tmp_path):
    with pytest.raises(SystemExit) as exc:
        main(["assess", str(UR5), "--resolution", "abc"])
    assert exc.value.code == 2
    for extra, key in [
        (["--resolution", "0"], "--resolution"),
        (["--resolution", "nan"], "--resolution"),
        (["--resolution", "inf"], "--resolution"),
        (["--max-memory", "lots"], "--max-memory"),
        (["--max-memory=-1G"], "--max-memory"),
        (["--max-memory", "0"], "--max-memory"),
        (["--fail-on", "x"], "--fail-on"),
        (["--fail-on", "SIL 2"], "--fail-on"),  # a SIL for an iso13849 layout
    ]:
        out, argv = _assess(tmp_path, *extra)
        assert main(argv) == 2, extra
        err = capsys.readouterr().err
        assert f"error: {key}: " in err and "Traceback" not in err, err
        assert not out.exists()


def test_fail_on_is_refused_before_any_work(tmp_path):
    """A real process: the progress lines show nothing was computed and nothing was written."""
    out = tmp_path / "out"
    proc = subprocess.run(
        [sys.executable, "-m", "cara", "assess", str(UR5), "-o", str(out), "--fail-on", "x"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 2
    assert (
        "unknown --fail-on level" in proc.stderr
        and "one of ['a', 'b', 'c', 'd', 'e']" in proc.stderr
    )
    assert "reach volume" not in proc.stderr and not out.exists()


def test_output_that_is_a_file_is_refused(tmp_path, capsys):
    f = tmp_path / "a_file"
    f.write_text("keep me")
    assert main(["assess", str(UR5), "-o", str(f), "-q"]) == 2
    assert "output is not a folder" in capsys.readouterr().err
    assert f.read_text() == "keep me"


@pytest.mark.parametrize(
    "level, method", [("SIL 2", "iec62061"), ("2", "iec62061"), ("low", "hrn"), ("High", "hrn")]
)
def test_fail_on_levels_of_every_scheme(level, method):
    from cara.risk.levels import fail_on_rank

    assert fail_on_rank(method, level) >= 1


# ----------------------------------------------------------------------------- memory


def test_parse_memory():
    assert parse_memory("8G") == 8 * 2**30
    assert parse_memory("512M") == 512 * 2**20
    assert parse_memory("1.5GiB") == int(1.5 * 2**30)
    assert parse_memory("2") == 2 * 2**30
    assert parse_memory("1000B") == 1000


def test_estimate_grows_with_cells_and_robots():
    one = estimate_memory((100, 100, 100), 1, 0.02, limit=2**40, source="test")
    two = estimate_memory((100, 100, 100), 2, 0.02, limit=2**40, source="test")
    assert one.bytes == FIXED_BYTES + 10**6 * (BYTES_PER_CELL + BYTES_PER_CELL_PER_ROBOT)
    assert two.bytes - one.bytes == 10**6 * BYTES_PER_CELL_PER_ROBOT


@pytest.mark.parametrize("limit_gib", [0.5, 2.0, 11.0])
def test_finest_resolution_is_the_finest_that_fits(limit_gib):
    est = estimate_memory((404, 308, 270), 1, 0.01, limit=int(limit_gib * 2**30), source="t")
    r = est.finest_resolution()
    ext = np.array(est.shape) * est.resolution
    per = BYTES_PER_CELL + BYTES_PER_CELL_PER_ROBOT

    def need(res):
        return FIXED_BYTES + np.prod(np.ceil(ext / res - 1e-9)) * per

    assert need(r) <= est.limit < need(r - 0.001)


def test_too_fine_a_resolution_is_refused_before_allocating(tmp_path, capsys):
    bad = tmp_path / "fine.yaml"
    bad.write_text(UR5.read_text().replace("resolution: 0.02", "resolution: 0.001"))
    shutil.copytree(UR5.parent / "meshes", tmp_path / "meshes")
    out = tmp_path / "out"
    assert main(["assess", str(bad), "-o", str(out), "-q", "--max-memory", "4G"]) == 2
    err = capsys.readouterr().err
    assert f"{bad}: assessment.resolution: the assessment grid would not fit in memory" in err
    assert "found 0.001 m" in err and "limit 4 GiB, --max-memory" in err
    finest = float(err.split("expected a voxel edge of at least ")[1].split(" m")[0])
    assert 0.001 < finest < 0.05
    assert not out.exists() and "Traceback" not in err
    # the resolution it names does fit
    assert main(["check", str(bad), "--resolution", str(finest), "--max-memory", "4G"]) == 0
    assert main(["check", str(bad), "--resolution", str(finest - 0.001), "--max-memory", "4G"]) == 2


# ----------------------------------------------------------------------------- check == assess


@pytest.fixture()
def heldout_copy(tmp_path):
    dst = tmp_path / "h"
    shutil.copytree(HELDOUT, dst)
    return dst


def _check_and_assess_agree(path, tmp_path, capsys, needle):
    assert main(["check", str(path)]) == 2
    check_err = capsys.readouterr().err
    out = tmp_path / "out"
    assert main(["assess", str(path), "-o", str(out), "-q"]) == 2
    assess_err = capsys.readouterr().err
    assert needle in check_err and check_err == assess_err and not out.exists()


def test_check_refuses_an_unknown_joint_like_assess(heldout_copy, tmp_path, capsys):
    src = heldout_copy / "custom_urdf.yaml"
    bad = heldout_copy / "joint.yaml"
    bad.write_text(
        src.read_text().replace(
            "    payload: 0.2", "    payload: 0.2\n    joint_limits: {no_such_joint: [-10, 10]}"
        )
    )
    _check_and_assess_agree(
        bad, tmp_path, capsys, "robots[0].joint_limits.no_such_joint: unknown joint"
    )


def test_check_refuses_a_missing_urdf_mesh_like_assess(heldout_copy, tmp_path, capsys):
    (heldout_copy / "models" / "qa_arm" / "meshes" / "fore.stl").unlink()
    _check_and_assess_agree(
        heldout_copy / "custom_urdf.yaml", tmp_path, capsys, "fore.stl could not be found"
    )
    assert main(["check", str(heldout_copy / "custom_urdf.yaml")]) == 2
    err = capsys.readouterr().err
    assert f"{heldout_copy / 'custom_urdf.yaml'}: robots[0].urdf: in " in err  # layout and key


def test_check_and_assess_share_one_validation_path():
    """cara check is prepare(); assess takes the Prepared and re-validates nothing."""
    import inspect

    import cara.commands.check as check
    import cara.pipeline as pipeline

    assert "prepare(" in inspect.getsource(check.run)
    assert "prepare(" in inspect.getsource(pipeline.assess)
    p = prepare(UR5, resolution=0.05)
    assert list(p.robots) == ["ur5"] and p.spec.voxel_size == 0.05 and p.memory.fits
