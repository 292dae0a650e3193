"""One reader of a layout's robot entry (cara.robots.load_robot_entry): the same bad entry
gives the same one-line message and exit 2 from every command that reads it (cara check,
assess, scenarios, verify, train), whichever side (assessment or simulation) would meet it
first."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from cara.cli import main

ROOT = Path(__file__).resolve().parents[1]
UR5 = ROOT / "layouts" / "ur5_workbench.yaml"

_BAD_URDF = '<robot name="broken"><link name="base"/><joint name="j1" type="revolute">'

#: (case, edit of the UR5 bench layout text, extra files, phrases the message must hold)
CASES = [
    (
        "unknown joint",
        lambda t: t.replace("shoulder_pan_joint: [-120, 120]", "shoulder_pam: [-120, 120]"),
        {},
        ["robots[0].joint_limits.shoulder_pam", "unknown joint", "shoulder_pan_joint"],
    ),
    (
        "limit outside the hardware",
        lambda t: t.replace("shoulder_pan_joint: [-120, 120]", "shoulder_pan_joint: [400, 500]"),
        {},
        ["robots[0].joint_limits.shoulder_pan_joint", "outside the hardware range"],
    ),
    (
        "unreadable URDF",
        lambda t: t.replace("    model: ur5 ", "    urdf: arm.urdf "),
        {"arm.urdf": _BAD_URDF},
        ["robots[0].urdf", "arm.urdf"],
    ),
]


def _layout(tmp_path: Path, edit, files: dict) -> Path:
    shutil.copytree(ROOT / "layouts" / "meshes", tmp_path / "meshes")
    text = UR5.read_text(encoding="utf-8")
    new = edit(text)
    assert new != text
    for name, content in files.items():
        (tmp_path / name).write_text(content, encoding="utf-8")
    path = tmp_path / "layout.yaml"
    path.write_text(new, encoding="utf-8")
    return path


def _train_config(tmp_path: Path, layout: Path) -> Path:
    path = tmp_path / "train.yaml"
    path.write_text(
        "cara_training: 1\nname: bad_robot\n"
        f"env: {{layout: {layout}, robot: ur5, task: screw_driving}}\n"
        "agent: {algo: her_td3}\ntotal_steps: 100\nepoch_steps: 100\n",
        encoding="utf-8",
    )
    return path


@pytest.mark.parametrize(("case", "edit", "files", "phrases"), CASES, ids=[c[0] for c in CASES])
def test_same_bad_robot_entry_same_message_from_every_command(
    tmp_path, capsys, case, edit, files, phrases
):
    path = _layout(tmp_path, edit, files)
    out = tmp_path / "out"
    commands = {
        "check": ["check", str(path)],
        "assess": ["assess", str(path), "-o", str(out / "a"), "-q"],
        "scenarios": ["scenarios", str(path), "-n", "2", "-o", str(out / "s.npz")],
        "verify": ["verify", str(path), "--policy", "straight", "-n", "1", "-o", str(out / "v")],
        "train": ["train", str(_train_config(tmp_path, path)), "-o", str(out / "t")],
    }
    messages = {}
    for name, argv in commands.items():
        assert main(argv) == 2, name
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith("error: "), (name, err)
        messages[name] = err[0]
    first = messages["assess"]
    assert str(path) in first
    for phrase in phrases:
        assert phrase in first, (case, phrase, first)
    assert messages == dict.fromkeys(commands, first)
    assert not out.exists()  # nothing half-written


def test_the_env_reads_the_entry_through_cara_robots(tmp_path):
    """`SafeReachEnv.from_layout` raises the very error of the assessment's preflight."""
    from cara.envs import SafeReachEnv
    from cara.errors import ModelLoadError
    from cara.preflight import prepare

    path = _layout(tmp_path, *CASES[1][1:3])
    with pytest.raises(ModelLoadError) as env_err:
        SafeReachEnv.from_layout(path)
    with pytest.raises(ModelLoadError) as assess_err:
        prepare(path)
    assert str(env_err.value) == str(assess_err.value)


def test_unknown_robot_id_is_one_error_everywhere(tmp_path, capsys):
    """Choosing a robot entry by id is one function (cara.layout.select.select_robot)."""
    from cara.envs import SafeReachEnv
    from cara.errors import LayoutError

    with pytest.raises(LayoutError) as env_err:
        SafeReachEnv.from_layout(UR5, robot="kuka")
    want = str(env_err.value)
    assert "no robot with this id" in want and "'kuka'" in want and "['ur5']" in want
    out = tmp_path / "out"
    for argv in (
        ["scenarios", str(UR5), "--robot", "kuka", "-n", "2", "-o", str(out / "s.npz")],
        ["verify", str(UR5), "--robot", "kuka", "--policy", "straight", "-o", str(out / "v")],
    ):
        assert main(argv) == 2
        assert capsys.readouterr().err.strip() == f"error: {want}"
    assert not out.exists()
