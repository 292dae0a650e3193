"""Human labels for the ids the assessment document uses (risk-graph classes, ISO 12100
elements, measure kinds, hazard types, life-cycle phases). Display only: the document keeps
its ids; the report shows these words.
"""

from __future__ import annotations

import re

__all__ = [
    "PARAM_LABELS",
    "HIDDEN_PARAMS",
    "class_label",
    "element_label",
    "humanise",
    "measure_kind_label",
    "hazard_type_label",
    "phase_label",
    "ANNEX_B_NOTE",
]

#: Row titles of the risk parameters.
PARAM_LABELS = {
    "severity": "severity S",
    "frequency": "frequency / exposure F",
    "avoidance": "possibility of avoidance P",
    "probability": "probability of the hazardous event",
    "exposure": "exposure",
    "plr": "required performance level PLr",
    "Se": "severity Se",
    "Fr": "frequency and duration Fr",
    "Pr": "probability of the hazardous event Pr",
    "Av": "avoidance Av",
    "Cl": "class Cl = Fr + Pr + Av",
    "sil": "required SIL",
    "LO": "likelihood of occurrence LO",
    "FE": "frequency of exposure FE",
    "DPH": "degree of possible harm DPH",
    "NP": "number of persons NP",
    "hrn": "hazard rating number HRN",
    "band": "HRN band",
}

#: Internal fields of a before/after record that are not shown as rows (the level is shown as
#: the PLr / SIL / band; the graph PLr only where it differs, as a note).
HIDDEN_PARAMS = frozenset(
    {"graph_plr", "rank", "level", "scheme", "standard", "unverified", "justification"}
)

_CLASSES = {
    "S1": "S1 slight, normally reversible",
    "S2": "S2 serious, normally irreversible or death",
    "F1": "F1 seldom to less often, or short exposure",
    "F2": "F2 frequent to continuous, or long exposure",
    "P1": "P1 possible under specific conditions",
    "P2": "P2 scarcely possible",
}

_ELEMENTS = {
    "first_aid": "reversible, first aid",
    "medical": "reversible, medical attention",
    "irreversible_minor": "irreversible (broken limb, lost finger)",
    "irreversible_major": "irreversible (death, lost eye or arm)",
    "negligible": "negligible",
    "rarely": "rarely",
    "possible": "possible",
    "likely": "likely",
    "very_high": "very high",
    "impossible": "impossible",
}

_MEASURES = {
    "ssm": "speed and separation monitoring (protective field)",
    "pfl": "power and force limiting",
    "reduced_speed": "safety-rated reduced speed",
    "axis_limits": "safety-rated soft axis limits",
    "guard": "fixed or interlocked guard",
    "espe_distance": "ESPE separation distance",
}

#: ISO 12100:2010 Annex B: group 1 mechanical (numbering [V] via GOST ISO 12100); the
#: consequences "crushing", "impact" ([M], Table B.1 wording from memory).
_HAZARDS = {
    "impact": "1 mechanical: impact",
    "crushing": "1 mechanical: crushing",
    "shearing": "1 mechanical: shearing",
    "cutting": "1 mechanical: cutting or severing",
    "entanglement": "1 mechanical: entanglement",
    "drawing_in": "1 mechanical: drawing-in or trapping",
    "stabbing": "1 mechanical: stabbing or puncture",
}
ANNEX_B_NOTE = (
    "Hazard types by ISO 12100:2010 Annex B, Table B.1 (group 1 mechanical; the group "
    "numbering is confirmed, the wording of the consequences is unverified)."
)

_PHASES = {
    "transport": "transport",
    "assembly_installation": "assembly and installation",
    "commissioning": "commissioning",
    "setting": "setting, teaching/programming, process changeover",
    "operation": "operation",
    "cleaning": "cleaning",
    "maintenance": "maintenance",
    "fault_finding": "fault finding / troubleshooting",
    "decommissioning": "decommissioning, dismantling",
}

_WORD = re.compile(r"\b(" + "|".join(sorted(_ELEMENTS, key=len, reverse=True)) + r")\b")


def class_label(value) -> str:
    """'S2' → 'S2 serious, normally irreversible or death'; other values unchanged."""
    return _CLASSES.get(str(value), str(value)) if value is not None else "—"


def element_label(value) -> str:
    return _ELEMENTS.get(str(value), str(value).replace("_", " "))


def humanise(text: str) -> str:
    """Element ids inside free text replaced by their labels (``irreversible_major`` →
    ``irreversible (death, lost eye or arm)``)."""
    return _WORD.sub(lambda m: _ELEMENTS[m.group(1)], str(text))


def measure_kind_label(kind) -> str:
    return _MEASURES.get(str(kind), str(kind).replace("_", " "))


def hazard_type_label(kind) -> str:
    return _HAZARDS.get(str(kind), f"{kind} (group not classified)")


def phase_label(phase) -> str:
    return _PHASES.get(str(phase), str(phase).replace("_", " "))
