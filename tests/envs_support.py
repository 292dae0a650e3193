"""Shared helper of the environment tests: a hand-built scenario in an env's cell."""

from __future__ import annotations

import numpy as np

from cara.scenarios.types import BoxObstacle, DynamicsParams, Scenario


def cell_scenario(cell, goal, boxes=(), velocities=None, human=None, process_seed=7) -> Scenario:
    """A validation scenario in ``cell`` (a CellSpec); ``boxes``: ((center, half_size), ...),
    cell frame, metres; ``velocities``: one (3,) m/s per box (None: all static)."""
    obstacles = []
    for i, (c, h) in enumerate(boxes):
        v = np.zeros(3) if velocities is None else np.asarray(velocities[i], float)
        obstacles.append(
            BoxObstacle(np.asarray(c, float), np.asarray(h, float), v, bool(np.any(v)), "near")
        )
    return Scenario(
        goal=np.asarray(goal, float),
        obstacles=tuple(obstacles),
        human=human,
        workspace_lower=cell.workspace_lower,
        workspace_upper=cell.workspace_upper,
        table_center=cell.table.center,
        table_half_size=cell.table.half_size,
        process_seed=process_seed,
        dynamics=DynamicsParams(),
        index=0,
        seed=0,
        split="validation",
    )
