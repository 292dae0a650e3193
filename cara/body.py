"""Canonical ISO/TS 15066 (Annex A, Table A.2) body-region ids shared by every module.

The numbers for each region (limits, spring constants, masses) live in ``cara.risk``;
the height bands for a standing person live in ``cara.access``. This module holds names only.
"""

from __future__ import annotations

__all__ = ["BODY_REGIONS", "REGION_TITLES", "NO_CONTACT_REGIONS"]

#: Region ids in the order of ISO/TS 15066:2016 Table A.2 (head to foot).
BODY_REGIONS: tuple[str, ...] = (
    "skull_forehead",
    "face",
    "neck",
    "back_shoulders",
    "chest",
    "abdomen",
    "pelvis",
    "upper_arms_elbows",
    "lower_arms_wrists",
    "hands_fingers",
    "thighs_knees",
    "lower_legs",
)

REGION_TITLES: dict[str, str] = {
    "skull_forehead": "Skull and forehead",
    "face": "Face",
    "neck": "Neck",
    "back_shoulders": "Back and shoulders",
    "chest": "Chest",
    "abdomen": "Abdomen",
    "pelvis": "Pelvis",
    "upper_arms_elbows": "Upper arms and elbow joints",
    "lower_arms_wrists": "Lower arms and wrist joints",
    "hands_fingers": "Hands and fingers",
    "thighs_knees": "Thighs and knees",
    "lower_legs": "Lower legs",
}

#: Regions where ISO/TS 15066 gives no transient limit: contact is not permissible.
NO_CONTACT_REGIONS: frozenset[str] = frozenset({"skull_forehead", "face"})
