"""cara.measures: safety measures with computed parameters and the residual risk.

Computed quantities follow the record of docs/architecture.md (:class:`Quantity`).
"""

from cara.measures.axis_limits import apply_axis_checks
from cara.measures.evaluate import MeasureRecord, Options, RiskResult, ZoneRisk, estimate, evaluate
from cara.measures.guards import minimum_gap, opening_safety_distance, reach_over_distance
from cara.measures.iso13855 import parallel_distance, perpendicular_distance, reach_over_c_ro
from cara.measures.pfl import clamping_check, pfl_speed, transfer_energy
from cara.measures.quantity import Input, Quantity
from cara.measures.ssm import protective_separation_distance

__all__ = [
    "apply_axis_checks",
    "evaluate",
    "estimate",
    "Options",
    "RiskResult",
    "ZoneRisk",
    "MeasureRecord",
    "Quantity",
    "Input",
    "perpendicular_distance",
    "parallel_distance",
    "reach_over_c_ro",
    "protective_separation_distance",
    "pfl_speed",
    "clamping_check",
    "transfer_energy",
    "opening_safety_distance",
    "reach_over_distance",
    "minimum_gap",
]
