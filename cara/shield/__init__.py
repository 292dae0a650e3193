"""cara.shield: a run-time safety shield between any policy and the arm (docs/shield.md).

- :class:`Shield` / :func:`install_shield` (``cara.shield.filter``): the env's motion filter;
  scales or stops joint motions that could touch a box (or fixture) or meet the person's
  reachable set before the robot can stop. :class:`ShieldStats`: interventions and time.
- :class:`ShieldConfig` (``cara.shield.config``): clearances, the person's ISO 13855 speeds,
  reaction and stopping times.
- :class:`SweepBound` (``cara.shield.sweep``): per-geom travel bound of a joint motion;
  :func:`clearances` (``cara.shield.distance``): distance lower bounds from the env's geoms.
"""

from cara.shield.config import ShieldConfig
from cara.shield.distance import clearances
from cara.shield.filter import Shield, ShieldStats, install_shield
from cara.shield.sweep import SweepBound

__all__ = ["Shield", "ShieldConfig", "ShieldStats", "SweepBound", "clearances", "install_shield"]
