"""Validation scenario sets from ``cara.scenarios`` for an environment's built-in cell.

``cara.scenarios.generate`` needs a :class:`~cara.scenarios.context.ScenarioContext` (normally
built from a layout and a reach grid). For the bundled training configs there is no layout, so
:func:`cell_context` builds one from the env's :class:`~cara.envs.cells.CellSpec`:

- reach := every voxel of the 5 cm grid covering the cell's goal box (the region the env's own
  sampler draws goals from): the validation goals are the 5 cm grid points of that box;
- task box := the goal box; table := the cell's table; no access areas, no hazard zones (so
  strategies with a person are refused: use a layout-based scenario file for those);
- keep-out := the env's :meth:`~cara.envs.SafeReachEnv.home_keepout` capsules (one around
  each robot collision geom in the home pose, grown by ``KEEPOUT_MARGIN_M``), so no validation
  episode starts with an obstacle on the arm.
"""

from __future__ import annotations

import numpy as np

__all__ = ["cell_context", "validation_scenarios"]


def cell_context(env, robot_id: str = "robot"):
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
        layout_sha256="",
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
    )


def validation_scenarios(env, strategy: str, episodes: int | None, seed: int = 0) -> list:
    """The ``cara.scenarios`` validation set (5 cm goal grid) of ``strategy`` for ``env``.

    episodes : None for the whole set, else that many scenarios at evenly spaced indices of it
        (a spatially spread subset of the grid, the same every call).
    Returns a list of :class:`cara.scenarios.Scenario`.
    """
    from cara.scenarios import generate

    scen = generate(cell_context(env), strategy, "validation", None, seed)
    n = len(scen)
    if episodes is None or episodes >= n:
        idx = np.arange(n)
    else:
        idx = np.unique(np.linspace(0, n - 1, episodes).round().astype(int))
    return [scen[int(i)] for i in idx]
