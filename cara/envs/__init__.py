"""cara.envs: Gymnasium safe-reach environments in MuJoCo (the only module that drives MuJoCo).

- :class:`SafeReachEnv` (``cara.envs.safe_reach``): goal-conditioned Dict observations,
  Cartesian TCP displacement actions through DLS IK, contact forces per obstacle from MuJoCo,
  the seed paper's sparse / HRA-2 / HRA-n rewards, ``compute_reward`` and
  ``compute_reward_components`` for HER.
- :class:`EnvConfig`, :class:`RewardConfig` (``cara.envs.config``); :class:`CellSpec`,
  :class:`ToolSpec`, :func:`builtin_cell` (``cara.envs.cells``). The robot of a cell is a
  ``cara.robots`` ``RobotModel``'s :attr:`~cara.robots.RobotModel.sim` (``cara.robots`` is the
  one reader of robot entries and files and holds the one registry of built-in ids).
- Layout files: ``SafeReachEnv.from_layout(path, robot=None, task=None, ...)``, on
  :func:`cara.envs.layout_cell.cell_from_layout`.
- Composition (as panda-gym: cell, sim, task): :class:`cara.envs.sim.Sim` is the one module
  that calls MuJoCo at run time (on the model :func:`cara.envs.scene.build_scene` compiles);
  :class:`cara.envs.task.SafeReachTask` (``env.task``) owns reward, success and the episode
  end; :class:`cara.envs.state.EpisodeState` (``env.state``) is the episode's typed state.

Importing this package registers ``cara/UR5SafeReach-v0``, ``cara/PandaSafeReach-v0``,
``cara/FetchSafeReach-v0`` (and UR3 / UR10) with Gymnasium; MuJoCo is imported only when an
environment builds its model. See docs/envs.md.
"""

from __future__ import annotations

import gymnasium as gym

from cara.envs.cells import BoxSpec, CellSpec, ToolSpec, builtin_cell
from cara.envs.config import FORCE_INDICATOR_CAP_N, REWARD_MODES, EnvConfig, RewardConfig

__all__ = [
    "ENV_IDS",
    "FORCE_INDICATOR_CAP_N",
    "REWARD_MODES",
    "BoxSpec",
    "CellSpec",
    "EnvConfig",
    "RewardConfig",
    "SafeReachEnv",
    "ToolSpec",
    "builtin_cell",
    "register_envs",
]

#: Registered environment id -> built-in robot (an id of ``cara.robots.BUILTIN_MODELS``).
ENV_IDS: dict[str, str] = {
    "cara/UR5SafeReach-v0": "ur5",
    "cara/PandaSafeReach-v0": "panda",
    "cara/FetchSafeReach-v0": "fetch",
    "cara/UR3SafeReach-v0": "ur3",
    "cara/UR10SafeReach-v0": "ur10",
}


def register_envs() -> None:
    """Register :data:`ENV_IDS` with Gymnasium (idempotent). The env truncates itself at
    ``EnvConfig.max_steps`` (100), so no TimeLimit wrapper is added."""
    for env_id, robot in ENV_IDS.items():
        if env_id not in gym.registry:
            gym.register(
                id=env_id,
                entry_point="cara.envs.safe_reach:SafeReachEnv",
                kwargs={"robot": robot},
                disable_env_checker=False,
            )


def __getattr__(name: str):
    if name == "SafeReachEnv":
        from cara.envs.safe_reach import SafeReachEnv

        return SafeReachEnv
    raise AttributeError(f"module 'cara.envs' has no attribute {name!r}")


register_envs()
