"""Required ISO 13855 distances of the safety devices already installed in the cell.

For every light curtain / light beam (perpendicular approach unless the device says parallel)
and every robot it stops: the minimum distance S with T = device response + robot reaction +
robot stop (the same three time terms as SSM, ``cara.measures.separation``), plus C_RO (reaching over, ISO 13855:2010 Table 1) where the upper edge of the detection
zone and the hazard height are known. The pipeline compares S with the device's real position.
"""

from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType

from cara.measures.iso13855 import parallel_distance, perpendicular_distance, reach_over_c_ro
from cara.measures.quantity import Quantity
from cara.rules.facts import CellFacts, ZoneFacts

__all__ = ["DeviceDistance", "installed_device_distances"]

_ESPE = ("light_curtain", "light_beam")


@dataclass(frozen=True)
class DeviceDistance:
    """Required distance of device ``device`` for ``robot``: ``quantities`` (S, and C_RO when
    computable), ``skipped`` (why not computed, '' if computed)."""

    device: str
    robot: str
    quantities: tuple[Quantity, ...]
    skipped: str = ""

    def parameters(self) -> MappingProxyType:
        total = sum(q.value for q in self.quantities if q.value is not None)
        return MappingProxyType(
            {
                "device": self.device,
                "robot": self.robot,
                "required_distance_mm": total,
                "skipped": self.skipped,
            }
        )


def installed_device_distances(
    cell: CellFacts, zones: tuple[ZoneFacts, ...], robot_reaction_s: float = 0.05
) -> tuple[DeviceDistance, ...]:
    """ISO 13855 distances (edition ``cell.iso13855_edition``) for installed ESPEs;
    ``robot_reaction_s`` is the robot reaction time (s) between the device output and the
    start of the stop."""
    out = []
    for dev in cell.devices:
        if dev.kind not in _ESPE:
            continue
        for robot in cell.robots:
            if dev.robots and robot.id not in dev.robots:
                continue
            if dev.response_time is None:
                out.append(DeviceDistance(dev.id, robot.id, (), "device response time unknown"))
                continue
            T = dev.response_time + robot_reaction_s + robot.stopping_time
            t_src = (
                f"T = device response {dev.response_time:g} s + robot reaction "
                f"{robot_reaction_s:g} s + robot stop {robot.stopping_time:g} s"
            )
            # a light beam without a resolution is treated as arm/leg detection (40 < d <= 70)
            d_mm = dev.detection_capability * 1000.0 if dev.detection_capability else 70.0
            if dev.approach == "parallel":
                if dev.height is None:
                    out.append(
                        DeviceDistance(dev.id, robot.id, (), "detection-plane height unknown")
                    )
                    continue
                qs = (
                    parallel_distance(
                        T,
                        dev.height * 1000.0,
                        d_mm,
                        edition=cell.iso13855_edition,
                        t_source=t_src,
                    ),
                )
            else:
                qs = (
                    perpendicular_distance(T, d_mm, edition=cell.iso13855_edition, t_source=t_src),
                )
                tops = [z.height_range_m[1] for z in zones if z.robot == robot.id]
                if dev.heights is not None and tops:
                    b = dev.heights[1] * 1000.0
                    if b >= 900.0:
                        a = min(max(tops) * 1000.0, 2600.0)
                        qs = qs + (reach_over_c_ro(a, b),)
            out.append(DeviceDistance(dev.id, robot.id, qs))
    return tuple(out)
