"""cara.rules: the expert rule engine (rules are YAML data over plain fact records)."""

from cara.rules.engine import MEASURE_KINDS, Finding, Rule, RuleSet, builtin_rules, load_rules
from cara.rules.facts import AreaFacts, CellFacts, DeviceFacts, RobotFacts, ZoneFacts
from cara.rules.record import FACT_FIELDS, zone_record

__all__ = [
    "load_rules",
    "builtin_rules",
    "Rule",
    "RuleSet",
    "Finding",
    "MEASURE_KINDS",
    "FACT_FIELDS",
    "zone_record",
    "RobotFacts",
    "AreaFacts",
    "DeviceFacts",
    "CellFacts",
    "ZoneFacts",
]
