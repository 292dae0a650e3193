"""Smoke-level checks of the built-in registry and RobotModel (real models, no mocks)."""

from __future__ import annotations

import numpy as np
import pytest

from cara.robots import BUILTIN_MODELS, load_builtin


@pytest.fixture(scope="module")
def ur5():
    return load_builtin("ur5")


def test_registry_has_the_five_builtins():
    assert set(BUILTIN_MODELS) == {"ur3", "ur5", "ur10", "panda", "fetch"}


def test_ur5_fk_batch_matches_link_poses_and_pinocchio(ur5):
    rng = np.random.default_rng(1)
    Q = rng.uniform(ur5.lower, ur5.upper, size=(20, ur5.nq))
    T = ur5.fk_batch(Q)
    assert T.shape == (20, len(ur5.link_names), 4, 4)
    for k in range(20):
        ref = ur5._backend.frame_poses(Q[k])
        for i, name in enumerate(ur5.link_names[1:], start=1):
            np.testing.assert_allclose(T[k, i], ref[name], atol=1e-12)


def test_ur5_collision_meshes_cover_the_arm(ur5):
    meshes = ur5.collision_meshes()
    for link in ("shoulder_link", "upper_arm_link", "forearm_link", "wrist_3_link"):
        assert len(meshes[link].faces) > 0
