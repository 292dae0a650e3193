"""The environments' scenarios come from :mod:`cara.scenarios` (one generator for training and
validation, built-in cells and layout cells alike).

:func:`cell_context` makes the :class:`cara.scenarios.ScenarioContext` of an env's cell:

- reach := every voxel of the 5 cm grid covering the cell's goal box (the task region of a
  layout cell); the winnability check (below) is what rules out goals the TCP cannot reach;
- task box := the goal box; table := the cell's table (for a layout cell the table under the
  task region, as ``context_from_layout`` picks it); no access areas, no hazard zones (so
  strategies with a person are refused: use a layout-based scenario file for those);
- keep-out := the env's :meth:`~cara.envs.SafeReachEnv.home_keepout` capsules, so no episode
  starts with an obstacle on the arm;
- winnability := the env's :meth:`~cara.envs.SafeReachEnv.winnability_check`, so every
  scenario has a contact-free goal configuration (unwinnable ones are redrawn);
- layout_sha256 := the cell's layout hash ('' for a built-in cell).

:func:`training_strategy` is the strategy of the env's own sampler: ``EnvConfig.strategy`` if
set, else cara's defaults (``scenarios/default.yaml``: bands, box sizes, clearances, dynamics)
with exactly ``n_obstacles`` boxes, all static or all dynamic (``EnvConfig.dynamic``) -- the
``static3`` / ``dynamic3`` strategies for three boxes.
"""

from __future__ import annotations

import numpy as np

from cara.errors import ConfigError

__all__ = ["cell_context", "training_strategy"]


def cell_context(env, robot_id: str = "robot", winnable: bool = True):
    """ScenarioContext (see the module docstring) for a ``SafeReachEnv``'s cell."""
    from cara.geometry.grid import GridSpec, VoxelGrid
    from cara.scenarios.context import ScenarioContext

    cell = env.cell
    spec = GridSpec.covering(np.asarray(cell.goal_lower), np.asarray(cell.goal_upper), 0.05)
    reach = VoxelGrid(spec, np.ones(tuple(spec.shape), dtype=bool))
    segments, radii = env.home_keepout()
    base = np.asarray(cell.base, dtype=float)[:3, 3]
    return ScenarioContext(
        robot_id=robot_id,
        task_id="goal_box",
        layout_sha256=str(getattr(cell, "layout_sha256", "") or ""),
        robot_base=base,
        reach=reach,
        task_lower=np.asarray(cell.goal_lower, dtype=float),
        task_upper=np.asarray(cell.goal_upper, dtype=float),
        table_center=np.asarray(cell.table.center, dtype=float),
        table_half_size=np.asarray(cell.table.half_size, dtype=float),
        areas=(),
        area_ids=(),
        zones=(),
        keepout_segments=segments,
        keepout_radii=radii,
        winnability=env.winnability_check() if winnable else None,
    )


def training_strategy(config):
    """The :class:`cara.scenarios.Strategy` of the env's own sampler for ``config``
    (:class:`cara.envs.EnvConfig`; see the module docstring)."""
    from cara.scenarios.generate import MAX_OBSTACLES
    from cara.scenarios.strategy import load_strategy, parse_strategy

    if config.strategy is not None:
        return load_strategy(config.strategy)
    k = int(config.n_obstacles)
    if k > MAX_OBSTACLES:
        raise ConfigError(
            "the env's scenario sampler places at most 3 boxes",
            key_path="env.n_obstacles",
            found=str(k),
            expected=f"<= {MAX_OBSTACLES}, or scenarios= from a file",
        )
    kind = "dynamic" if config.dynamic else "static"
    return parse_strategy(
        {
            "version": 1,
            "name": f"env_{kind}{k}",
            "description": f"the env's own sampler: {k} {kind} box obstacle(s), cara defaults",
            "obstacles": {
                "count": {"min": k, "max": k},
                "dynamic_share": 1.0 if config.dynamic else 0.0,
            },
        }
    )
