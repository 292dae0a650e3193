"""Plain fact records of a small test cell (one UR5-like robot, two access areas) shared by
the rule, risk and measure tests. Values are test inputs, not cara defaults."""

from __future__ import annotations

from cara.rules import AreaFacts, CellFacts, RobotFacts

FLOOR = ((-1.5, -1.5), (2.5, -1.5), (2.5, 1.5), (-1.5, 1.5))  # m, cell frame

ROBOT = dict(
    tcp_speed=1.0,  # m/s
    stopping_time=0.35,  # s
    stopping_distance=0.25,  # m
    effective_mass=8.0,  # kg
    moving_mass=18.0,  # kg
    reach_radius=0.85,  # m
)


def robot_facts(robot_id: str, **overrides) -> RobotFacts:
    """:data:`ROBOT` with ``overrides`` applied."""
    return RobotFacts(robot_id, **(ROBOT | overrides))


def cell_facts(robot: RobotFacts, *, rare_area: str, devices=(), **cell) -> CellFacts:
    """One robot, an operator area ``op`` (30/h x 20 s) and a rare area (0.1/h x 300 s)."""
    areas = (
        AreaFacts("op", per_hour=30, duration_s=20),
        AreaFacts(rare_area, per_hour=0.1, duration_s=300),
    )
    return CellFacts(robots=(robot,), areas=areas, devices=devices, floor=FLOOR, **cell)
