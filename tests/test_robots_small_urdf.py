"""A 3-link URDF written here: FK, effective mass and meshes against hand computations."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from cara.errors import ModelLoadError
from cara.robots import load_builtin, load_robot, load_urdf

URDF = """<?xml version="1.0"?>
<robot name="three">
  <link name="base_link"/>
  <link name="link1">
    <inertial><origin xyz="0 0 0"/><mass value="2.0"/>
      <inertia ixx="0.01" iyy="0.01" izz="0.02" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><mesh filename="package://testpkg/meshes/column.stl"/></geometry>
    </collision>
  </link>
  <link name="link2">
    <inertial><origin xyz="0.15 0 0"/><mass value="1.5"/>
      <inertia ixx="0.001" iyy="0.01" izz="0.012" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0.125 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.04" length="0.25"/></geometry></collision>
  </link>
  <link name="link3">
    <inertial><origin xyz="0.1 0 0"/><mass value="0.5"/>
      <inertia ixx="0.0005" iyy="0.002" izz="0.003" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0.05 0 0"/><geometry><sphere radius="0.03"/></geometry></collision>
  </link>
  <link name="tool0"/>
  <joint name="j1" type="revolute"><parent link="base_link"/><child link="link1"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
    <limit lower="-2.0" upper="2.0" effort="10" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="link1"/><child link="link2"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="10" velocity="1"/></joint>
  <joint name="j3" type="prismatic"><parent link="link2"/><child link="link3"/>
    <origin xyz="0.25 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0.0" upper="0.2" effort="10" velocity="1"/></joint>
  <joint name="flange" type="fixed"><parent link="link3"/><child link="tool0"/>
    <origin xyz="0.05 0 0"/></joint>
</robot>
"""


@pytest.fixture(scope="module")
def model_dir(tmp_path_factory):
    root = tmp_path_factory.mktemp("three")
    (root / "testpkg" / "meshes").mkdir(parents=True)
    column = trimesh.creation.box(extents=(0.08, 0.08, 0.3))
    column.apply_translation((0, 0, 0.15))
    column.export(root / "testpkg" / "meshes" / "column.stl")
    (root / "three.urdf").write_text(URDF)
    return root


@pytest.fixture(scope="module")
def robot(model_dir):
    return load_urdf(model_dir / "three.urdf", package_dirs=[model_dir])


def _rz(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def _ry(b):
    c, s = np.cos(b), np.sin(b)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def test_structure(robot):
    assert robot.joint_names == ("j1", "j2", "j3")
    assert robot.flange_link == "tool0"
    assert [j.kind for j in robot.chain if j.index >= 0] == ["revolute", "revolute", "prismatic"]
    np.testing.assert_array_equal(robot.lower, [-2.0, -1.5, 0.0])
    np.testing.assert_array_equal(robot.upper, [2.0, 1.5, 0.2])


@pytest.mark.parametrize("q", [(0.0, 0.0, 0.0), (0.4, -0.7, 0.12), (-1.9, 1.2, 0.2)])
def test_fk_matches_hand_computation(robot, q):
    a, b, c = q
    P = robot.link_poses(q)
    np.testing.assert_allclose(P["link1"][:3, 3], [0, 0, 0.1], atol=1e-12)
    np.testing.assert_allclose(P["link1"][:3, :3], _rz(a), atol=1e-12)
    np.testing.assert_allclose(P["link2"][:3, 3], [0, 0, 0.4], atol=1e-12)
    np.testing.assert_allclose(P["link2"][:3, :3], _rz(a) @ _ry(b), atol=1e-12)
    r = 0.25 + c + 0.05
    tip = np.array([0, 0, 0.4]) + _rz(a) @ _ry(b) @ np.array([r, 0, 0])
    np.testing.assert_allclose(P["tool0"][:3, 3], tip, atol=1e-12)
    np.testing.assert_allclose(robot.tcp_pose(q)[:3, 3], tip, atol=1e-12)


def test_package_mesh_is_resolved_and_placed(robot):
    mesh = robot.collision_meshes_at((0.5, 0.0, 0.0))["link1"]
    # the column file spans z = 0..0.3 in link1, which sits at z = 0.1 in the cell
    np.testing.assert_allclose(mesh.bounds[:, 2], [0.1, 0.4], atol=1e-7)
    assert mesh.is_watertight and mesh.volume == pytest.approx(0.08 * 0.08 * 0.3, rel=1e-6)


def test_primitives_contain_the_true_shape(robot):
    meshes = robot.collision_meshes()
    cyl, sph = meshes["link2"], meshes["link3"]
    assert cyl.is_watertight and sph.is_watertight
    assert cyl.volume >= np.pi * 0.04**2 * 0.25
    assert cyl.volume <= np.pi * 0.04**2 * 0.25 * 1.01
    assert sph.volume >= 4 / 3 * np.pi * 0.03**3
    # the sphere's centre is at x = 0.05 in link3; the cylinder axis along link2's x
    np.testing.assert_allclose(sph.bounding_box.centroid, [0.05, 0, 0], atol=1e-9)
    assert cyl.bounds[0, 0] == pytest.approx(0.0, abs=1e-9)
    assert cyl.bounds[1, 0] == pytest.approx(0.25, abs=1e-9)


def _hand_masses(c, payload=0.0):
    x3 = 0.25 + c + 0.1  # link3 com from the j2 axis
    r = 0.25 + c + 0.05  # TCP from the j2 axis
    m_x = 0.5 + payload
    M22 = 1.5 * 0.15**2 + 0.01 + 0.5 * x3**2 + 0.002 + payload * r**2
    M11 = 0.02 + 1.5 * 0.15**2 + 0.012 + 0.5 * x3**2 + 0.003 + payload * r**2
    return m_x, M11 / r**2, M22 / r**2


@pytest.mark.parametrize("payload", [0.0, 2.0])
def test_effective_mass_equals_the_hand_formula(model_dir, payload):
    robot = load_urdf(model_dir / "three.urdf", package_dirs=[model_dir], payload=payload)
    q = (0.3, 0.0, 0.05)
    m_x, m_t, m_z = _hand_masses(0.05, payload)
    # at j2 = 0 the arm points along Rz(0.3) x; the tangential direction is Rz(0.3) y
    ex, ey = _rz(0.3)[:, 0], _rz(0.3)[:, 1]
    assert robot.effective_mass(q, ex) == pytest.approx(m_x, rel=1e-9)
    assert robot.effective_mass(q, ey) == pytest.approx(m_t, rel=1e-9)
    assert robot.effective_mass(q, [0, 0, -1]) == pytest.approx(m_z, rel=1e-9)


def test_tool_becomes_a_link_and_moves_the_tcp(model_dir):
    robot = load_urdf(
        model_dir / "three.urdf",
        package_dirs=[model_dir],
        tool={"capsule": {"length": 0.18, "radius": 0.03}, "mass": 1.2},
    )
    assert "tool" in robot.link_names
    q = (0.0, 0.0, 0.0)
    P = robot.link_poses(q)
    np.testing.assert_allclose(P["tool"], P["tool0"], atol=1e-12)
    np.testing.assert_allclose(
        robot.tcp_pose(q)[:3, 3], P["tool0"][:3, 3] + 0.18 * P["tool0"][:3, 2]
    )
    tool_mesh = robot.collision_meshes_at(q)["tool"]
    along = (tool_mesh.vertices - P["tool0"][:3, 3]) @ P["tool0"][:3, 2]
    # capsule around the segment z = 0..0.18, radius 0.03, tessellated outside the surface
    assert tool_mesh.is_watertight
    assert -0.031 < along.min() <= -0.03 and 0.21 <= along.max() < 0.211
    assert robot.moving_mass == pytest.approx(2.0 + 1.5 + 0.5 + 1.2)


def test_load_robot_reads_a_layout_entry_in_degrees(model_dir):
    spec = {
        "id": "arm",
        "urdf": "three.urdf",
        "package_dirs": ["."],
        "base": {"xyz": [1.0, 0.0, 0.8], "rpy": [0, 0, 90]},
        "joint_limits": {"j1": [-45, 45], "j3": [0.0, 0.1]},
        "payload": 0.5,
    }
    robot = load_robot(spec, model_dir)
    np.testing.assert_allclose(robot.lower, [-np.pi / 4, -1.5, 0.0])
    np.testing.assert_allclose(robot.upper, [np.pi / 4, 1.5, 0.1])
    tcp = robot.tcp_pose((0.0, 0.0, 0.0))[:3, 3]
    np.testing.assert_allclose(tcp, [1.0, 0.30, 1.2], atol=1e-12)


def test_load_robot_builtin_with_tool():
    spec = {
        "id": "ur5",
        "model": "ur5",
        "base": {"xyz": [0, 0, 0.8]},
        "tool": {"capsule": {"length": 0.18, "radius": 0.03}, "edges": "blunt", "mass": 1.2},
        "joint_limits": {"shoulder_pan_joint": [-120, 120]},
    }
    robot = load_robot(spec, ".")
    assert robot.upper[0] == pytest.approx(np.deg2rad(120))
    assert robot.tool.edges == "blunt"
    q = np.zeros(6)
    flange = robot.link_poses(q)["tool0"]
    np.testing.assert_allclose(
        robot.tcp_pose(q)[:3, 3], flange[:3, 3] + 0.18 * flange[:3, 2], atol=1e-12
    )
    assert robot.base[2, 3] == 0.8


def test_errors_name_the_key_and_the_choices(model_dir, tmp_path):
    with pytest.raises(ModelLoadError, match="unknown joint.*j9.*one of"):
        load_urdf(model_dir / "three.urdf", [model_dir], joint_limits={"j9": (0, 1)})
    with pytest.raises(ModelLoadError, match="robots\\[2\\].joint_limits.bogus"):
        load_robot(
            {"model": "ur5", "joint_limits": {"bogus": [0, 1]}},
            ".",
            file="cell.yaml",
            key_path="robots[2]",
        )
    with pytest.raises(ModelLoadError, match="outside the hardware"):
        load_builtin("panda", joint_limits={"panda_joint4": (0.5, 1.0)})
    with pytest.raises(ModelLoadError, match="unknown built-in.*one of"):
        load_builtin("ur7")
    with pytest.raises(ModelLoadError, match="mesh"):
        load_urdf(model_dir / "three.urdf", package_dirs=[tmp_path])
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'>")
    with pytest.raises(ModelLoadError, match="bad.urdf"):
        load_urdf(bad)


def test_wider_software_limits_warn_and_intersect():
    robot = load_builtin("panda", joint_limits={"panda_joint1": (-4.0, 1.0)})
    assert robot.lower[0] == pytest.approx(-2.8973) and robot.upper[0] == 1.0
    assert any("panda_joint1" in w and "intersection" in w for w in robot.warnings)


def test_layout_models_are_read_duck_typed(model_dir):
    from cara.layout.schema import RobotSpec

    (model_dir / "tool.stl").write_bytes(
        trimesh.creation.box(extents=(0.02, 0.02, 0.1)).export(file_type="stl")
    )
    spec = RobotSpec.model_validate(
        {
            "id": "ur5",
            "model": "ur5",
            "base": {"xyz": [0.0, 0.0, 0.8], "rpy": [0, 0, 180]},
            "joint_limits": {"elbow_joint": [-90, 90]},
            "tool": {
                "mesh": {"file": str(model_dir / "tool.stl")},
                "mass": 0.4,
                "offset": {"xyz": [0, 0, 0.05]},
            },
            "payload": 1.0,
        }
    )
    robot = load_robot(spec, model_dir)
    assert robot.upper[2] == pytest.approx(np.pi / 2)
    np.testing.assert_allclose(robot.base, spec.base.matrix(), atol=1e-15)
    q = np.zeros(6)
    flange = robot.link_poses(q)["tool0"]
    # mesh spans z = -0.05..0.05, offset 0.05: tip at 0.10 along the flange z axis
    np.testing.assert_allclose(
        robot.tcp_pose(q)[:3, 3], flange[:3, 3] + 0.10 * flange[:3, 2], atol=1e-7
    )
