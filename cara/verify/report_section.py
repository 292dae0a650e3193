"""The ``verification`` section that ``cara verify --assessment`` writes into assessment.json.

:func:`verification_section` builds it from the counts of the validation split (per hazard
zone: a person placed at the zone) and, optionally, of the blocked split (scenarios the
straight line loses and a planner wins; no person, so no per-zone counts). The top level is
the validation split (the keys :func:`cara.verify.measured_risk.measured_risk` gives, which
:func:`cara.verify.measured_risk.attach_verification` requires); ``blocked`` holds the blocked
split's totals. :func:`check_same_layout` refuses an assessment of another layout.

What the figures are (written into every section as ``evidence``): counts of kinematic MuJoCo
rollouts of one policy on seeded scenarios -- evidence from simulation, not a performance level
(PL) or a validation of a safety function.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from cara.errors import ConfigError
from cara.verify.measured_risk import measured_risk, wilson_interval

__all__ = ["EVIDENCE", "FORMAT", "check_same_layout", "verification_section"]

#: Version tag of the section.
FORMAT = "cara.verification/1"
#: What the measured figures are (copied into every section and shown in the report).
EVIDENCE = (
    "Evidence from simulation: counts of deterministic rollouts of the policy in cara's "
    "kinematic MuJoCo model of the cell on seeded scenarios (strategy and seed below; with the "
    "strategy 'human' a person model moves at random in the access areas, half of the persons "
    "at a hazard zone). These rates are not a performance level "
    "(PL), a PFH or a validation of a safety function (ISO 13849-1/-2); they do not change the "
    "risk estimation above and hold only for the simulated cell, policy and scenarios."
)


def check_same_layout(document: Mapping, assessment_file, loaded, layout_file) -> None:
    """Raise ConfigError unless ``document`` (an assessment) is of ``loaded`` (the layout
    loaded from ``layout_file``): equal ``layout.sha256`` (file bytes)."""
    sha = str((document.get("layout") or {}).get("sha256", ""))
    if sha != loaded.sha256:
        folder = Path(assessment_file).parent
        raise ConfigError(
            "the assessment is of another layout (or of an earlier version of it)",
            file=assessment_file,
            key_path="layout.sha256",
            found=f"{sha[:12]}... ({(document.get('layout') or {}).get('path', '?')})",
            expected=(
                f"{loaded.sha256[:12]}..., the sha256 of {layout_file} "
                f"(run `cara assess {layout_file} -o {folder}` first)"
            ),
        )


def _split_summary(part: Mapping, policy: str) -> dict:
    """measured_risk of one split plus its run settings."""
    stats, totals = part["stats"], part["totals"]
    out = measured_risk(stats, policy=policy)
    out.pop("note")
    out.pop("policy")
    out["safe_successes"] = int(stats.safe_successes)
    out["safe_success_ci95"] = list(wilson_interval(stats.safe_successes, stats.episodes))
    out["success"] = stats.successes / stats.episodes
    out["reached_before_contact"] = totals.reached_before_contact
    out["strategy"] = str(part["strategy"])
    out["seed"] = int(part["seed"])
    out["scenario_notes"] = [str(n) for n in part.get("notes", ())]
    return out


def verification_section(
    *, policy: str, ctx, document: Mapping, validation: Mapping, blocked: Mapping | None = None
) -> dict:
    """The JSON-able ``verification`` section.

    policy : the policy's name; ctx : the ScenarioContext of the run (robot, task, layout
    sha256); document : the assessment (its hazard zones of ``ctx.robot_id`` are all listed,
    untested ones with ``episodes: 0``); validation / blocked : ``{"stats":
    VerificationStats, "totals": RolloutStats, "notes": [str], "strategy": str, "seed": int}``.

    Returns the validation split's :func:`measured_risk` (``hazard_zones`` per zone:
    episodes, contacts, person_contacts, max_contact_force_n, collision_rate with
    collision_rate_ci95, safe_success) with ``format``, ``evidence``, ``split``,
    ``robot``, ``task``, ``layout_sha256``, ``success``, ``safe_success_ci95``, ``strategy``,
    ``seed``, ``scenario_notes`` and ``blocked`` (the blocked split's totals, or None).
    """
    zones = [
        str(z["id"])
        for z in document.get("hazard_zones") or []
        if isinstance(z, Mapping) and z.get("robot", ctx.robot_id) == ctx.robot_id
    ]
    if not zones and document.get("hazard_zones"):
        raise ConfigError(
            "the assessment has no hazard zone of this robot",
            key_path="hazard_zones[].robot",
            found=str(sorted({str(z.get("robot")) for z in document["hazard_zones"]})),
            expected=f"zones of {ctx.robot_id!r} (--robot)",
        )
    stats = validation["stats"]
    section = {"format": FORMAT, "evidence": EVIDENCE}
    section.update(measured_risk(stats, policy=policy, zones=zones))
    val = _split_summary(validation, policy)
    section.update(
        {
            "split": "validation",
            "robot": ctx.robot_id,
            "task": ctx.task_id,
            "layout_sha256": ctx.layout_sha256,
            "success": val["success"],
            "safe_successes": val["safe_successes"],
            "safe_success_ci95": val["safe_success_ci95"],
            "reached_before_contact": val["reached_before_contact"],
            "strategy": val["strategy"],
            "seed": val["seed"],
            "scenario_notes": val["scenario_notes"],
            "blocked": None if blocked is None else _blocked(blocked, policy),
        }
    )
    return section


def _blocked(part: Mapping, policy: str) -> dict:
    out = _split_summary(part, policy)
    out.pop("hazard_zones")  # the blocked split places no person: no zone is tested there
    return out
