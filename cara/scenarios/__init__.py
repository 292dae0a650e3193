"""cara.scenarios: seeded scenario generation from hazard zones and tasks (no RL imports).

Frames and units: cell frame (x, y on the floor, z up, floor at z = 0), metres, m/s, seconds,
radians. See ``docs/scenarios.md``.

- Types the environments consume: :class:`Scenario`, :class:`BoxObstacle`,
  :class:`HumanMotion`, :class:`ScenarioBatch` (structure of arrays), :class:`DynamicsParams`.
- :class:`DynamicObstacleProcess`: the seeded motion of dynamic obstacles, stepped with ``dt``.
"""

from cara.scenarios.dynamics import DynamicObstacleProcess, ObstacleTrajectory
from cara.scenarios.types import (
    HUMAN_KINDS,
    OBSTACLE_BANDS,
    SPLITS,
    BoxObstacle,
    DynamicsParams,
    HumanMotion,
    Scenario,
    ScenarioBatch,
)

__all__ = [
    "HUMAN_KINDS",
    "OBSTACLE_BANDS",
    "SPLITS",
    "BoxObstacle",
    "DynamicsParams",
    "DynamicObstacleProcess",
    "HumanMotion",
    "ObstacleTrajectory",
    "Scenario",
    "ScenarioBatch",
]
