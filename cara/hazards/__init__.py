"""cara.hazards: hazard zones = robot reach ∩ human access, typed (impact, crushing).

``hazard_zones(layout, robot_ids, reaches, access, spec, fixed=None) -> tuple[HazardZone, ...]``.
"""

from cara.hazards.zones import HAZARD_TYPES, HazardZone, hazard_zones

__all__ = ["HAZARD_TYPES", "HazardZone", "hazard_zones"]
