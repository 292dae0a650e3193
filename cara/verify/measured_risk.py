"""Measured risk: verification rollouts as the ``verification`` section of the assessment document.

:func:`verification_rollouts` runs a policy over validation scenarios and counts, per episode,
success, collision (any robot contact with a box or the person) and the highest contact force
per obstacle slot and for the person; episodes whose person was placed at a hazard zone
(``Scenario.human.zone``) are counted for that zone. :func:`measured_risk` turns those counts
(or :class:`cara.verify.RolloutStats`, or a mapping zone id -> stats) into a JSON-able dict;
:func:`attach_verification` puts it into a copy of the assessment document.

The collision rate comes with its Wilson score interval (95 %). Contact forces come from the
kinematic simulation of :mod:`cara.envs` (penetration responses): they are collision
indicators, not ISO/TS 15066 forces, and the section says so.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass

import numpy as np

from cara.errors import ConfigError
from cara.verify.rollout import RolloutStats, rollout_episodes

__all__ = [
    "FORCE_NOTE",
    "Z95",
    "VerificationStats",
    "ZoneCounts",
    "attach_verification",
    "measured_risk",
    "verification_counts",
    "verification_rollouts",
    "wilson_interval",
]

#: Standard normal quantile of the two-sided 95 % interval.
Z95 = 1.959963984540054
#: What the forces in the section mean (copied into every section).
FORCE_NOTE = (
    "contact forces in the kinematic simulation are collision indicators, not ISO/TS 15066 forces"
)
_REQUIRED = ("policy", "episodes", "safe_success", "collision_rate", "collision_rate_ci95")


@dataclass(frozen=True)
class ZoneCounts:
    """Episodes of one hazard zone: ``episodes`` placed there, ``contacts`` of them with any
    robot contact, ``person_contacts`` with contact with the person, ``max_contact_force_n``
    (N, simulation indicator), ``safe_successes`` (goal reached with no contact in the whole
    episode; -1: not counted)."""

    episodes: int
    contacts: int
    person_contacts: int = 0
    max_contact_force_n: float = 0.0
    safe_successes: int = -1


@dataclass(frozen=True)
class VerificationStats:
    """Counts of :func:`verification_rollouts`.

    episodes, successes, safe_successes (goal reached with no contact in the whole episode),
    collisions (episodes with any contact with a box or the person): int.
    max_contact_force_n : ((object, N), ...) -- highest force per obstacle slot
        (``obstacle0``...) and ``person`` (simulation indicators).
    zones : ((zone id, :class:`ZoneCounts`), ...); mean_return : float.
    """

    episodes: int
    successes: int
    safe_successes: int
    collisions: int
    max_contact_force_n: tuple[tuple[str, float], ...]
    zones: tuple[tuple[str, ZoneCounts], ...]
    mean_return: float


def wilson_interval(k: int, n: int, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval of a proportion ``k / n`` (``z``: normal quantile, 95 % default).

    Returns ``(lo, hi)`` within [0, 1]; ``(0.0, 1.0)`` when ``n == 0`` (nothing measured).
    """
    if n < 0 or k < 0 or k > n:
        raise ConfigError(
            "bad count for a proportion", key_path="k, n", found=f"{k}, {n}", expected="0 <= k <= n"
        )
    if n == 0:
        return 0.0, 1.0
    p = k / n
    z2 = z * z
    centre = (p + z2 / (2 * n)) / (1 + z2 / n)
    half = z * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n)) / (1 + z2 / n)
    lo, hi = max(0.0, centre - half), min(1.0, centre + half)
    # Exact ends: no events -> lo = 0, all events -> hi = 1 (avoid rounding residue).
    return (0.0 if k == 0 else lo), (1.0 if k == n else hi)


def _object_names(env) -> list[str]:
    cfg = env.config
    return [f"obstacle{k}" for k in range(cfg.n_obstacles)] + (["person"] if cfg.human else [])


def verification_rollouts(policy, env, scenarios: Iterable) -> VerificationStats:
    """Roll ``policy`` out once per scenario (``env.reset(options={"scenario": s})``),
    deterministically (``policy.predict(obs, deterministic=True)``), with
    :func:`cara.verify.rollout.rollout_episodes`, and count per obstacle slot and hazard zone.

    env : a safe-reach env (:mod:`cara.envs`), or a sequence of identically configured ones
    (episodes then run in lockstep, as in :func:`cara.verify.evaluate`; a network policy's
    batched evaluation may then change forces in their last digits); scenarios :
    ``Scenario`` objects (a ``ScenarioSet``, a batch or a list). A scenario's zone is its
    person's ``zone`` ('' none). Raises ConfigError when there are no scenarios.
    """
    scenarios = list(scenarios)
    if not scenarios:
        raise ConfigError(
            "no verification scenarios", key_path="scenarios", found="0", expected=">= 1"
        )
    records = rollout_episodes(policy, env, scenarios=scenarios)
    return verification_counts(env, scenarios, records)


def verification_counts(env, scenarios: list, records) -> VerificationStats:
    """The counts of :func:`verification_rollouts` from its ``records``
    (:func:`cara.verify.rollout_episodes` of ``scenarios``, in order) on ``env`` (one or a
    sequence of identically configured envs)."""
    first = env[0] if isinstance(env, (list, tuple)) else env
    names = _object_names(first)
    person = len(names) - 1 if first.config.human else -1
    fmax = np.zeros(len(names))
    zones: dict[str, list] = {}
    for scenario, rec in zip(scenarios, records, strict=True):
        fmax = np.maximum(fmax, rec.object_forces)
        zone = getattr(getattr(scenario, "human", None), "zone", "") or ""
        if zone:
            z = zones.setdefault(zone, [0, 0, 0, 0.0, 0])
            z[0] += 1
            z[1] += rec.collided
            z[2] += person >= 0 and rec.object_forces[person] > 0
            z[3] = max(z[3], rec.max_contact_force)
            z[4] += rec.safe_success
    return VerificationStats(
        episodes=len(records),
        successes=sum(r.success for r in records),
        safe_successes=sum(r.safe_success for r in records),
        collisions=sum(r.collided for r in records),
        max_contact_force_n=tuple((name, float(f)) for name, f in zip(names, fmax, strict=True)),
        zones=tuple(
            (zid, ZoneCounts(int(a), int(b), int(c), float(d), int(e)))
            for zid, (a, b, c, d, e) in sorted(zones.items())
        ),
        mean_return=float(np.mean([r.episode_return for r in records])),
    )


def _counts(stats) -> tuple[int, int, int, float, dict]:
    """(episodes, safe successes, collisions, max force, per-object forces) of one stats."""
    if isinstance(stats, VerificationStats):
        forces = dict(stats.max_contact_force_n)
        top = max(forces.values(), default=0.0)
        return stats.episodes, stats.safe_successes, stats.collisions, top, forces
    if isinstance(stats, RolloutStats):
        n = int(stats.episodes)
        return (
            n,
            int(round(stats.safe_success * n)),
            int(round(stats.collision * n)),
            float(stats.max_contact_force),
            {},
        )
    raise ConfigError(
        "unsupported verification statistics",
        key_path="stats",
        found=type(stats).__name__,
        expected="VerificationStats | RolloutStats | {zone id: either}",
    )


def _zone_record(n: int, contacts: int, force: float, *, safe: int = -1, person=None) -> dict:
    """One zone's entry of the section: counts, collision rate (``None`` when untested) with
    its Wilson 95 % interval, safe success (``None`` when untested or not counted)."""
    rec = {"contacts": int(contacts), "episodes": int(n)}
    if person is not None:
        rec["person_contacts"] = int(person)
    rec["max_contact_force_n"] = float(force)
    rec["collision_rate"] = contacts / n if n else None
    rec["collision_rate_ci95"] = list(wilson_interval(int(contacts), int(n)))
    if safe >= 0:
        rec["safe_successes"] = int(safe)
    rec["safe_success"] = safe / n if n and safe >= 0 else None
    return rec


def measured_risk(stats, *, policy: str, zones: Iterable[str] = ()) -> dict:
    """The JSON-able ``verification`` section of the assessment document.

    stats : :class:`VerificationStats` (zones from the scenarios' persons), a
        :class:`RolloutStats` (no per-zone counts), or a mapping ``{zone id: stats}`` of
        per-zone validation runs (totals are their sums).
    policy : the policy's name; zones : hazard-zone ids to list even when no episode tested them
        (they then show ``episodes: 0``: untested, not safe).

    Returns ``{"policy", "episodes", "safe_success", "collisions", "collision_rate",
    "collision_rate_ci95" (Wilson, 95 %), "max_contact_force_n" ({object: N}), "hazard_zones"
    ({zone id: {"contacts", "episodes", "person_contacts" (when counted),
    "max_contact_force_n", "collision_rate" (None: untested), "collision_rate_ci95",
    "safe_successes" (when counted), "safe_success" (None: untested or not counted)}}),
    "note"}``.
    """
    if not isinstance(policy, str) or not policy:
        raise ConfigError(
            "the policy needs a name", key_path="policy", found=repr(policy), expected="a string"
        )
    per_zone: dict[str, dict] = {}
    if isinstance(stats, Mapping):
        if not stats:
            raise ConfigError(
                "no verification statistics", key_path="stats", found="{}", expected=">= 1 zone"
            )
        n = safe = coll = 0
        top, forces = 0.0, {}
        for zid, zs in stats.items():
            zn, zsafe, zcoll, ztop, zf = _counts(zs)
            n, safe, coll, top = n + zn, safe + zsafe, coll + zcoll, max(top, ztop)
            for name, f in zf.items():
                forces[name] = max(forces.get(name, 0.0), f)
            per_zone[str(zid)] = _zone_record(zn, zcoll, ztop, safe=zsafe)
    else:
        n, safe, coll, top, forces = _counts(stats)
        for zid, zc in getattr(stats, "zones", ()):
            per_zone[zid] = _zone_record(
                zc.episodes,
                zc.contacts,
                zc.max_contact_force_n,
                safe=zc.safe_successes,
                person=zc.person_contacts,
            )
    for zid in zones:
        per_zone.setdefault(str(zid), _zone_record(0, 0, 0.0))
    if n <= 0:
        raise ConfigError(
            "no verification episodes", key_path="stats.episodes", found=str(n), expected=">= 1"
        )
    lo, hi = wilson_interval(coll, n)
    return {
        "policy": policy,
        "episodes": int(n),
        "safe_success": safe / n,
        "collisions": int(coll),
        "collision_rate": coll / n,
        "collision_rate_ci95": [lo, hi],
        "max_contact_force_n": {k: float(v) for k, v in forces.items()} or {"any": float(top)},
        "hazard_zones": dict(sorted(per_zone.items())),
        "note": FORCE_NOTE,
    }


def attach_verification(document: dict, section: dict) -> dict:
    """A copy of the assessment ``document`` with ``section`` (from :func:`measured_risk`) as its
    ``verification`` entry; the input is not modified.

    Raises ConfigError if the section lacks a required key or names a hazard zone the document
    does not have (when the document lists ``hazard_zones``).
    """
    if not isinstance(document, Mapping):
        raise ConfigError(
            "the assessment document must be a dict",
            key_path="document",
            found=type(document).__name__,
            expected="dict",
        )
    missing = [k for k in _REQUIRED if k not in section]
    if missing:
        raise ConfigError(
            "verification section is incomplete",
            key_path="verification",
            found=f"missing {missing}",
            expected=f"keys {list(_REQUIRED)} (see measured_risk)",
        )
    known = [z.get("id") for z in document.get("hazard_zones", ()) if isinstance(z, Mapping)]
    if "hazard_zones" in document:
        unknown = sorted(set(section.get("hazard_zones", {})) - set(known))
        if unknown:
            raise ConfigError(
                "verification names hazard zones the assessment does not have",
                key_path="verification.hazard_zones",
                found=str(unknown),
                expected=f"ids of hazard_zones[]: {known}",
            )
    out = copy.deepcopy(dict(document))
    out["verification"] = copy.deepcopy(dict(section))
    return out
