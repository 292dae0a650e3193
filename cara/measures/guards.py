"""Guards and fences: ISO 13857:2019 safety distances and ISO 13854:2017 minimum gaps (mm)."""

from __future__ import annotations

from cara.measures.quantity import Input, Quantity
from cara.risk.tables import load_standard, marked

__all__ = ["OPENING_SHAPES", "opening_safety_distance", "reach_over_distance", "minimum_gap"]

OPENING_SHAPES: tuple[str, ...] = ("slot", "square", "round")


def opening_safety_distance(e: float, shape: str, *, slot_length: float | None = None) -> Quantity:
    """Safety distance s_r (mm) for reaching through a regular opening of size ``e`` (mm: slot
    width, square side or hole diameter), persons >= 14 years, ISO 13857:2019 Table 4. A slot of
    20 < e <= 30 mm with ``slot_length`` <= 65 mm needs 200 mm (the thumb acts as a stop)."""
    if shape not in OPENING_SHAPES:
        raise ValueError(f"opening shape {shape!r} is not one of {OPENING_SHAPES}")
    if not e > 0:
        raise ValueError(f"opening e must be > 0 mm; found {e}")
    t = load_standard("iso13857")["table4"]
    notes = []
    for row in t["rows"]:
        if e <= row["max_e"]:
            value = float(row[shape])
            break
    else:
        raise ValueError(
            f"opening e = {e} mm > 120 mm: use the reach-over distances (ISO 13857 4.2.2)"
        )
    ss = t["short_slot"]
    if (
        shape == "slot"
        and slot_length is not None
        and ss["max_e_min"] < e <= ss["max_e"]
        and slot_length <= ss["max_length"]
    ):
        value = float(ss["value"])
        notes.append("slot length <= 65 mm: the thumb acts as a stop, 200 mm")
    return Quantity(
        "s_r",
        f"safety distance through a {shape} opening",
        value,
        "mm",
        "ISO 13857 Table 4 lookup",
        (("e", Input(e, "mm", "opening size")),),
        "ISO 13857:2019",
        "4.2.4, Table 4",
        False,
        tuple(notes),
    )


def reach_over_distance(structure_height_mm: float) -> Quantity:
    """Horizontal distance (mm) from a fence to the hazard zone under cara's conservative
    reach-over model (850 mm upper-limb reach beyond the fence edge, no 2-D table shipped).
    Structures below 1000 mm do not restrict reach: the value is then None."""
    t = load_standard("iso13857")
    hmin = marked(t["min_structure_height_mm"]).value
    notes = ["conservative model: 850 mm upper-limb reach over any structure (not Table 1/2)"]
    value = float(marked(t["reach_over_mm"]).value)
    if structure_height_mm < hmin:
        value = None
        notes.append(f"structure below {hmin} mm does not restrict reach: not a guard")
    elif structure_height_mm < marked(t["high_risk_min_structure_height_mm"]).value:
        notes.append("structure below 1400 mm: not for high-risk zones without additional measures")
    return Quantity(
        "c",
        "reach-over safety distance",
        value,
        "mm",
        "c = 850 mm (upper limb, conservative)",
        (("b", Input(structure_height_mm, "mm", "height of the protective structure")),),
        "ISO 13857:2019",
        "4.2.2",
        False,
        tuple(notes),
    )


def minimum_gap(part: str) -> Quantity:
    """ISO 13854:2017 minimum gap (mm) to avoid crushing ``part`` (body, head, leg, foot,
    toes, arm, hand_wrist_fist, finger)."""
    gaps = load_standard("iso13854")["gaps_mm"]
    if part not in gaps:
        raise ValueError(f"body part {part!r} is not one of {sorted(gaps)}")
    m = marked(gaps[part])
    return Quantity(
        f"a[{part}]",
        f"minimum gap, {part}",
        float(m.value),
        "mm",
        "ISO 13854 Table 1 lookup",
        (),
        "ISO 13854:2017",
        "4, Table 1",
        m.unverified,
        (),
    )
