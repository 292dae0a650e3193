"""cara.verify.measured_risk: verification rollouts of a scripted policy in the UR5 layout env."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from test_envs_layout_scenarios import SHOULDER, ball_reach, zone_in

from cara.envs import SafeReachEnv
from cara.errors import ConfigError
from cara.layout import load_layout
from cara.scenarios import context_from_layout, generate
from cara.verify import StraightLinePolicy, evaluate
from cara.verify.measured_risk import (
    FORCE_NOTE,
    attach_verification,
    measured_risk,
    verification_rollouts,
    wilson_interval,
)

ROOT = Path(__file__).resolve().parents[1]
UR5 = ROOT / "layouts" / "ur5_workbench.yaml"
ZONE = "ur5-impact-1"


@pytest.fixture(scope="module")
def run():
    loaded = load_layout(UR5)
    reach = ball_reach(SHOULDER, 1.0)
    zone = zone_in(reach, ZONE, [0.0, -0.8, 0.8], [1.2, -0.3, 1.4])
    ctx = context_from_layout(loaded, reach, (zone,), robot="ur5")
    val = generate(ctx, "human", "validation", None, seed=3)
    picked = [val[i] for i in range(0, len(val), max(1, len(val) // 40))][:12]
    env = SafeReachEnv.from_layout(loaded, scenarios=val, n_obstacles=3, human=True)
    policy = StraightLinePolicy(env.config.step_size)
    return env, policy, picked, verification_rollouts(policy, env, picked)


def test_wilson_interval_known_values():
    lo, hi = wilson_interval(5, 10)
    assert lo == pytest.approx(0.236593, abs=1e-6) and hi == pytest.approx(0.763407, abs=1e-6)
    assert wilson_interval(0, 10) == (0.0, pytest.approx(3.841459 / 13.841459, abs=1e-6))
    assert wilson_interval(10, 10)[1] == 1.0 and wilson_interval(0, 0) == (0.0, 1.0)
    with pytest.raises(ConfigError):
        wilson_interval(3, 2)


def test_rollout_counts_agree_with_evaluate_and_zones(run):
    env, policy, picked, stats = run
    ref = evaluate(policy, env, scenarios=picked)
    assert stats.episodes == ref.episodes == len(picked)
    assert stats.safe_successes / stats.episodes == pytest.approx(ref.safe_success)
    assert stats.collisions / stats.episodes == pytest.approx(ref.collision)
    forces = dict(stats.max_contact_force_n)
    assert list(forces) == ["obstacle0", "obstacle1", "obstacle2", "person"]
    assert max(forces.values()) == pytest.approx(ref.max_contact_force)
    zoned = sum(1 for s in picked if s.human is not None and s.human.zone == ZONE)
    zones = dict(stats.zones)
    assert zoned > 0 and zones[ZONE].episodes == zoned
    assert 0 <= zones[ZONE].person_contacts <= zones[ZONE].contacts <= zoned
    # A safe success has no contact: at most the zone's contact-free episodes.
    assert 0 <= zones[ZONE].safe_successes <= zoned - zones[ZONE].contacts


def test_measured_risk_section_is_json_and_consistent(run):
    _, _, picked, stats = run
    section = measured_risk(stats, policy="straight-line", zones=[ZONE, "ur5-crushing-1"])
    assert json.loads(json.dumps(section)) == section
    n = len(picked)
    assert section["episodes"] == n and section["policy"] == "straight-line"
    assert section["collision_rate"] == stats.collisions / n
    assert section["collision_rate_ci95"] == list(wilson_interval(stats.collisions, n))
    lo, hi = section["collision_rate_ci95"]
    assert lo <= section["collision_rate"] <= hi
    assert section["hazard_zones"][ZONE]["episodes"] == dict(stats.zones)[ZONE].episodes
    # An untested zone is listed with no episodes (and the widest interval), not as safe.
    untested = section["hazard_zones"]["ur5-crushing-1"]
    assert untested["episodes"] == 0 and untested["collision_rate_ci95"] == [0.0, 1.0]
    assert untested["collision_rate"] is None and untested["safe_success"] is None
    tested, counts = section["hazard_zones"][ZONE], dict(stats.zones)[ZONE]
    assert tested["collision_rate"] == counts.contacts / counts.episodes
    assert tested["safe_success"] == counts.safe_successes / counts.episodes
    assert tested["person_contacts"] == counts.person_contacts
    lo, hi = tested["collision_rate_ci95"]
    assert lo <= tested["collision_rate"] <= hi
    assert section["note"] == FORCE_NOTE and "not ISO/TS 15066" in section["note"]


def test_per_zone_rollout_stats_are_summed(run):
    env, policy, picked, _ = run
    a = evaluate(policy, env, scenarios=picked[:4])
    b = evaluate(policy, env, scenarios=picked[4:])
    section = measured_risk({"z-a": a, "z-b": b}, policy="p")
    assert section["episodes"] == len(picked)
    total = round(a.collision * 4) + round(b.collision * (len(picked) - 4))
    assert section["collisions"] == total
    k = round(a.collision * 4)
    assert section["hazard_zones"]["z-a"] == {
        "contacts": k,
        "episodes": 4,
        "max_contact_force_n": a.max_contact_force,
        "collision_rate": k / 4,
        "collision_rate_ci95": list(wilson_interval(k, 4)),
        "safe_successes": round(a.safe_success * 4),
        "safe_success": round(a.safe_success * 4) / 4,
    }


def test_attach_verification_returns_a_new_document(run):
    _, _, _, stats = run
    doc = {"schema": "cara.assessment/1", "hazard_zones": [{"id": ZONE}], "risks": []}
    before = json.dumps(doc)
    section = measured_risk(stats, policy="straight-line")
    new = attach_verification(doc, section)
    assert json.dumps(doc) == before and "verification" not in doc
    assert new["verification"] == section and new["risks"] == [] and new is not doc
    with pytest.raises(ConfigError, match="ur5-impact-9"):
        attach_verification(doc, measured_risk(stats, policy="x", zones=["ur5-impact-9"]))
    with pytest.raises(ConfigError, match="collision_rate"):
        attach_verification(doc, {"policy": "x", "episodes": 1})
