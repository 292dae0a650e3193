"""`cara scenarios LAYOUT` keeps obstacles off the robot's home pose in the layout env.

Real bundled layouts, real reach grids (``reach_volume`` at 5 cm, written as the ``zones.npz``
of ``cara assess`` so the command does not recompute them), real MuJoCo contacts.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from cara.cli import main
from cara.envs import SafeReachEnv
from cara.geometry.reach import cell_grid_spec, reach_volume
from cara.layout import load_layout
from cara.robots import load_robot
from cara.scenarios import generate, load_scenarios
from cara.scenarios.context import context_from_layout
from cara.scenarios.placement import segment_point_distance

ROOT = Path(__file__).resolve().parents[1]
LAYOUTS = {
    "ur5": ROOT / "layouts" / "ur5_workbench.yaml",
    "fetch": ROOT / "layouts" / "fetch_cell.yaml",
}
STRATEGY = "static3"


def _cell(robot_id: str, folder: Path):
    """(robot id, layout path, loaded layout, reach grid, zones.npz path) of a bundled layout."""
    path = LAYOUTS[robot_id]
    loaded = load_layout(path)
    spec_robot = next(r for r in loaded.layout.robots if r.id == robot_id)
    robot = load_robot(spec_robot, loaded.root)
    reach = reach_volume(robot, cell_grid_spec(loaded.layout.cell.floor, [robot], 0.05)).grid
    zones = folder / "zones.npz"
    np.savez_compressed(
        zones,
        **{f"{robot_id}_reach": reach.occupancy},
        origin=reach.spec.origin_array,
        voxel_size=np.float64(reach.spec.voxel_size),
    )
    return robot_id, path, loaded, reach, zones


@pytest.fixture(scope="module")
def ur5_cell(tmp_path_factory):
    return _cell("ur5", tmp_path_factory.mktemp("ur5"))


@pytest.fixture(scope="module")
def fetch_cell(tmp_path_factory):
    return _cell("fetch", tmp_path_factory.mktemp("fetch"))


@pytest.fixture(params=sorted(LAYOUTS))
def cell(request):
    return request.getfixturevalue(f"{request.param}_cell")


def _starts_in_contact(env, scenarios) -> int:
    """Number of scenarios whose reset state has a robot-obstacle contact or a collision."""
    bad = 0
    for i in range(len(scenarios)):
        _, info = env.reset(options={"scenario": scenarios[i]})
        bad += bool(np.any(info["contact"]) or info["collided"])
    return bad


@pytest.mark.parametrize("split", ["train", "validation"])
def test_cli_scenarios_never_start_on_the_robot(cell, split, tmp_path, capsys):
    robot_id, layout, _, _, zones = cell
    out = tmp_path / "s.npz"
    size = ["-n", "300"] if split == "train" else []
    argv = ["scenarios", str(layout), "--zones", str(zones), "--strategy", STRATEGY]
    rc = main([*argv, "--split", split, *size, "--seed", "3", "-o", str(out)])
    assert rc == 0, capsys.readouterr().err
    scen = load_scenarios(out)
    batch = scen.batch
    # Static obstacles are really there (the test is not passing on empty scenes).
    assert batch.obstacle_active.sum() >= 2.5 * len(scen)
    assert not batch.obstacle_dynamic.any()
    env = SafeReachEnv.from_layout(layout, scenarios=out)
    try:
        # Physics: no scenario starts with an obstacle touching the robot.
        bad = _starts_in_contact(env, scen)
        assert bad == 0, f"{bad} of {len(scen)} scenarios start in contact"
        # Geometry: each obstacle's bounding sphere is clear of every home-pose capsule.
        segments, radii = env.home_keepout()
        centers = batch.obstacle_center[batch.obstacle_active]
        spheres = np.linalg.norm(batch.obstacle_half_size[batch.obstacle_active], axis=-1)
        for (a, b), r in zip(segments, radii, strict=True):
            assert np.all(segment_point_distance(a, b, centers) > r + spheres)
    finally:
        env.close()


def test_base_sphere_keepout_alone_lets_obstacles_start_on_the_arm(cell):
    """The same context with the old default keep-out (0.30 m at the base) fails the check."""
    robot_id, layout, loaded, reach, _ = cell
    ctx = context_from_layout(loaded, reach, ())
    assert ctx.keepout_radii.shape == (1,)
    scen = generate(ctx, STRATEGY, "validation", None, 3)
    env = SafeReachEnv.from_layout(layout)
    try:
        bad = _starts_in_contact(env, scen)
        assert bad > 0, f"0 of {len(scen)} scenarios start in contact with the base sphere"
    finally:
        env.close()


def test_layout_the_env_refuses_exits_2(fetch_cell, tmp_path, capsys):
    """A Fetch turned about z passes the scenario context but not the layout env: the env's
    one-line message, exit 2, no file."""
    _, layout, _, _, zones = fetch_cell
    text = layout.read_text(encoding="utf-8")
    rotated = text.replace(
        "base: {xyz: [0.0, 0.0, 0.0], rpy: [0, 0, 0]}",
        "base: {xyz: [0.0, 0.0, 0.0], rpy: [0, 0, 90]}",
    )
    assert rotated != text
    bad = tmp_path / "fetch_rotated.yaml"
    bad.write_text(rotated, encoding="utf-8")
    out = tmp_path / "s.npz"
    argv = ["scenarios", str(bad), "--zones", str(zones), "--strategy", STRATEGY, "-n", "5"]
    assert main([*argv, "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert "robots[0].base: an MJCF robot is placed by its own file" in err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert not out.exists()


def test_scenarios_never_imports_torch(ur5_cell, tmp_path):
    _, layout, _, _, zones = ur5_cell
    out = tmp_path / "s.npz"
    argv = ["scenarios", str(layout), "--zones", str(zones), "-n", "20", "-o", str(out)]
    code = (
        "import sys\nfrom cara.cli import main\n"
        f"rc = main({argv!r})\n"
        "assert rc == 0, rc\n"
        "bad = [m for m in ('torch', 'stable_baselines3') if m in sys.modules]\n"
        "assert not bad, bad\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, cwd=ROOT)
    assert out.is_file()
