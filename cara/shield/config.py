"""Options of the safety shield (:mod:`cara.shield`), each default with its source.

A pydantic model (frozen, unknown keys refused): a training config's ``shield:`` mapping and
:func:`load_shield_config` (``cara verify --shield FILE``) read it through :mod:`cara.config`,
with the file, line and key path of every bad value.

Lengths in metres, times in seconds, speeds in m/s.
"""

from __future__ import annotations

from pathlib import Path

from pydantic import BaseModel, ConfigDict, Field, StrictBool, StrictFloat, StrictInt

from cara.config import load_yaml_model
from cara.errors import ConfigError

__all__ = [
    "HAND_ARM_SPEED",
    "ShieldConfig",
    "WALKING_SPEED",
    "default_stop_time",
    "load_shield_config",
]

#: ISO 13855:2010 approach speed K of the hand / arm, 2000 mm/s (clause 6, perpendicular approach
#: with d <= 40 mm) [V: manufacturer manuals quoting the standard, shared standards reference].
HAND_ARM_SPEED = 2.0
#: ISO 13855:2010 walking approach speed K, 1600 mm/s (parallel approach; also ISO/TS 15066's
#: v_h "1.6 m/s if not monitored", whose exact wording is [M] unverified).
WALKING_SPEED = 1.6
#: cara's worst-case robot stop time when no datasheet figure is known (the same value as the
#: built-in datasheets' defaults: replace with measured stop data, ISO 10218-1 Annex B).
_WORST_STOP_TIME_S = 1.0


def default_stop_time(robot_name: str) -> tuple[float, str]:
    """``(stop time s, source)`` of a robot: the built-in datasheet's ``stop_time`` figure for a
    built-in robot id (marked when it is a cara default), else cara's worst case (1.0 s)."""
    from cara.robots import BUILTIN_MODELS

    entry = BUILTIN_MODELS.get(robot_name)
    if entry is None:
        return _WORST_STOP_TIME_S, "cara default, worst case (no datasheet for this robot)"
    fig = entry.datasheet.stop_time
    return float(fig.value), f"datasheet of {robot_name}: {fig.source}"


class ShieldConfig(BaseModel):
    """What the shield keeps clear and how it models the robot and the person.

    clearance_m : distance kept to every obstacle beyond the geoms' own contact margins
        (MuJoCo ``geom_margin``), covering the distance query's numerical tolerance
        (cara default 1 mm; MuJoCo's convex distance is exact to its ccd tolerance, 1e-6).
    fixtures : also keep the arm off the table and fixtures (default False: the env counts
        only boxes and the person as collisions).
    hand_arm_speed, walking_speed : m/s, the person's largest speed: arm and hand capsules move
        at most ``hand_arm_speed``, every other capsule at most ``walking_speed`` (ISO 13855's
        K values, :data:`HAND_ARM_SPEED`, :data:`WALKING_SPEED`).
    reaction_time_s : T_r, time from the observation the step acts on to the next decision
        (None: the env's ``control_dt``, one control step; add sensor latency for a real cell).
    stop_time_s : T_s, the robot's stopping time (None: :func:`default_stop_time` of the cell's
        robot: the built-in datasheet figure, a worst-case cara default until measured).
    braking_factor : share of the last step's speed kept on average while braking (1.0: no
        deceleration credit, the safe side; 0.5: constant deceleration).
    person_uncertainty_m : Z_d + Z_r of ISO/TS 15066 (sensor and robot position uncertainty;
        0 in simulation, where the person model is exact).
    substeps : pieces a motion is cut into when the start-point bound alone does not prove it
        for the person (each costs one kinematics pass and one distance query; cara default 4).
    advance_steps : most checks per step of the boxes' and fixtures' conservative advancement
        (each after the first costs one kinematics pass and one distance query; cara default
        8: a motion not proven in 8 advances is cut where the last one ended).
    """

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    clearance_m: StrictFloat = Field(0.001, ge=0)
    fixtures: StrictBool = False
    hand_arm_speed: StrictFloat = Field(HAND_ARM_SPEED, ge=0)
    walking_speed: StrictFloat = Field(WALKING_SPEED, ge=0)
    reaction_time_s: StrictFloat | None = Field(None, gt=0)
    stop_time_s: StrictFloat | None = Field(None, ge=0)
    braking_factor: StrictFloat = Field(1.0, ge=0)
    person_uncertainty_m: StrictFloat = Field(0.0, ge=0)
    substeps: StrictInt = Field(4, ge=1)
    advance_steps: StrictInt = Field(8, ge=1)


def load_shield_config(path: str | Path) -> ShieldConfig:
    """The shield settings of a YAML file (a mapping of :class:`ShieldConfig` keys; an empty
    file: the defaults), read by :func:`cara.config.load_yaml_model`: ConfigError naming the
    file, line, key path, what was found and what was expected."""
    return load_yaml_model(
        path,
        ShieldConfig,
        ConfigError,
        what="shield settings",
        expected="a mapping of shield settings (docs/shield.md)",
        empty_ok=True,
    )
