"""cara.scenarios: seeded scenario generation from hazard zones and tasks (no RL imports).

Frames and units: cell frame (x, y on the floor, z up, floor at z = 0), metres, m/s, seconds,
radians. See ``docs/scenarios.md``.

- Types the environments consume: :class:`Scenario`, :class:`BoxObstacle`,
  :class:`HumanMotion`, :class:`ScenarioBatch` (structure of arrays), :class:`DynamicsParams`.
- :class:`DynamicObstacleProcess`: the seeded motion of dynamic obstacles, stepped with ``dt``.
- :class:`ScenarioContext` / :func:`context_from_layout`: what generation needs, as arrays.
- :func:`generate` -> :class:`ScenarioSet`; :func:`save_scenarios` / :func:`load_scenarios`
  (``cara.scenarios/1`` NPZ files); :func:`load_strategy` (``scenarios/*.yaml``).
"""

from cara.scenarios.context import ScenarioContext, ZoneInfo, context_from_layout
from cara.scenarios.dynamics import DynamicObstacleProcess, DynamicsParams, ObstacleTrajectory
from cara.scenarios.files import FORMAT, load_scenarios, save_scenarios
from cara.scenarios.generate import ScenarioSet, generate
from cara.scenarios.human import CAPSULE_REGIONS, body_capsules
from cara.scenarios.strategy import Strategy, load_strategy, parse_strategy
from cara.scenarios.types import (
    HUMAN_KINDS,
    OBSTACLE_BANDS,
    SPLITS,
    BoxObstacle,
    HumanMotion,
    Scenario,
    ScenarioBatch,
)

__all__ = [
    "CAPSULE_REGIONS",
    "FORMAT",
    "ScenarioContext",
    "ScenarioSet",
    "Strategy",
    "ZoneInfo",
    "body_capsules",
    "context_from_layout",
    "generate",
    "load_scenarios",
    "load_strategy",
    "parse_strategy",
    "save_scenarios",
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
