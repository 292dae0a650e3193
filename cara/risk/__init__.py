"""cara.risk: ISO 12100 risk estimation (ISO 13849-1 graph, IEC 62061, HRN) and the
versioned standards tables. Pure: imports no geometry, robot or engine module."""

from cara.risk.biomech import RegionLimits, reduced_mass, region_limits, transient_speed_limit
from cara.risk.elements import AVOIDANCE, PROBABILITY, SEVERITY, RiskElements
from cara.risk.hrn import estimate_hrn
from cara.risk.iec62061 import estimate_iec62061
from cara.risk.iso13849 import estimate_iso13849, plr_from_graph
from cara.risk.result import SchemeResult
from cara.risk.tables import StandardTable, load_standard

__all__ = [
    "RiskElements",
    "SEVERITY",
    "PROBABILITY",
    "AVOIDANCE",
    "SchemeResult",
    "estimate_iso13849",
    "estimate_iec62061",
    "estimate_hrn",
    "plr_from_graph",
    "region_limits",
    "RegionLimits",
    "reduced_mass",
    "transient_speed_limit",
    "load_standard",
    "StandardTable",
]
