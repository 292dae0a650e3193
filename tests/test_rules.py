"""Rule engine: built-in rules, user rule files, and precise errors for bad rule files."""

import textwrap

import pytest

from cara.errors import RuleError
from cara.measures import Options, evaluate
from cara.rules import (
    FACT_FIELDS,
    AreaFacts,
    CellFacts,
    RobotFacts,
    ZoneFacts,
    builtin_rules,
    load_rules,
    zone_record,
)

CELL = CellFacts(
    robots=(
        RobotFacts(
            "r",
            tcp_speed=1.0,
            stopping_time=0.3,
            stopping_distance=0.2,
            effective_mass=8.0,
            tool_edges="edged",
        ),
    ),
    areas=(AreaFacts("op", per_hour=30, duration_s=20),),
)


def _write(tmp_path, body, name="rules.yaml"):
    p = tmp_path / name
    p.write_text(textwrap.dedent(body), encoding="utf-8")
    return p


GOOD = """\
cara_rules: 1
rules:
  - id: U-1
    when: "tcp_speed > 0.5"
    standard: ISO 12100:2010
    clause: "5.5"
    text: "fast"
  - id: U-2
    when: "tcp_speed > 0.5 and 'chest' in body_regions"
    standard: ISO 12100:2010
    clause: "5.5"
    text: "fast at the chest of $zone_id"
    sets: {severity: irreversible_major}
"""


def test_builtin_rules_load_and_cite_a_standard():
    rs = builtin_rules()
    assert len(rs.rules) >= 20
    ids = [r.id for r in rs.rules]
    assert len(ids) == len(set(ids))
    for r in rs.rules:
        assert r.standard.split(":")[0] and ":" in r.standard and r.clause


def test_findings_record_rule_standard_and_the_facts_read(tmp_path):
    rs = load_rules(_write(tmp_path, GOOD))
    rec = zone_record(CELL, ZoneFacts("z", "r", "impact", ("chest",), ("op",)))
    f = rs.evaluate(rec)
    assert [x.rule for x in f] == ["U-1", "U-2"]
    assert dict(f[1].facts) == {"tcp_speed": 1.0, "body_regions": ["chest"]}
    assert f[1].text == "fast at the chest of z" and f[1].standard == "ISO 12100:2010"
    rec_slow = zone_record(CELL, ZoneFacts("z", "r", "impact", ("chest",), ("op",)), tcp_speed=0.4)
    assert rs.evaluate(rec_slow) == ()


def test_user_rules_change_the_estimate(tmp_path):
    p = _write(tmp_path, GOOD)
    zone = ZoneFacts("z", "r", "impact", ("hands_fingers", "chest"), ("op",))
    base = evaluate(CELL, (zone,))
    extra = evaluate(CELL, (zone,), Options(rule_files=(p,)))
    assert {f.rule for f in extra.findings} - {f.rule for f in base.findings} == {"U-1", "U-2"}
    assert extra.risks[0].after.rank >= base.risks[0].after.rank


def test_edged_tool_and_head_rules_fire():
    rec = zone_record(CELL, ZoneFacts("z", "r", "impact", ("face",), ("op",)))
    rules = {f.rule: f for f in builtin_rules().evaluate(rec)}
    assert rules["SEV-HEAD-FACE"].sets["severity"] == "irreversible_major"
    assert "SEV-TOOL-EDGES" in rules and "M-AXIS-LIMITS" in rules
    assert "M-PFL-IMPACT" not in rules  # PFL is no answer for the head


def _err(tmp_path, body) -> RuleError:
    with pytest.raises(RuleError) as ei:
        load_rules(_write(tmp_path, body))
    return ei.value


def test_syntax_error_names_file_key_line_and_position(tmp_path):
    e = _err(tmp_path, GOOD.replace('"tcp_speed > 0.5 and', '"tcp_speed > > 0.5 and'))
    msg = str(e)
    assert "rules.yaml:9: rules[1].when" in msg
    assert "syntax error" in msg and "position 13 ('>')" in msg and "^" in msg
    assert e.key_path == "rules[1].when" and e.line == 9


def test_unknown_fact_lists_the_known_ones(tmp_path):
    e = _err(tmp_path, GOOD.replace('tcp_speed > 0.5"', 'tcp_sped > 0.5"'))
    msg = str(e)
    assert "unknown fact 'tcp_sped'" in msg and "did you mean 'tcp_speed'" in msg
    assert e.key_path == "rules[0].when" and e.line == 4
    for name in FACT_FIELDS:
        assert name in msg


@pytest.mark.parametrize(
    "old,new,key,words",
    [
        (
            '    clause: "5.5"\n    text: "fast"\n',
            '    text: "fast"\n',
            "rules[0]",
            "missing required key 'clause'",
        ),
        (
            "sets: {severity: irreversible_major}",
            "sets: {severity: deadly}",
            "rules[1].sets.severity",
            "unknown severity value",
        ),
        (
            "sets: {severity: irreversible_major}",
            "sets: {harm: x}",
            "rules[1].sets.harm",
            "unknown risk element",
        ),
        ("id: U-2", "id: U-1", "rules[1].id", "duplicate rule id"),
        ("id: U-2", "id: 2bad", "rules[1].id", "bad rule id"),
        ("cara_rules: 1", "cara_rules: 2", "cara_rules", "unsupported rule-file version"),
        (
            '    text: "fast"\n',
            '    text: "fast"\n    colour: red\n',
            "rules[0].colour",
            "unknown rule key",
        ),
        (
            'when: "tcp_speed > 0.5"',
            "when: \"tcp_speed > 'fast'\"",
            "rules[0].when",
            "invalid expression",
        ),
        ('when: "tcp_speed > 0.5"', "when: 12", "rules[0].when", "must be a non-empty string"),
    ],
)
def test_bad_rule_files_give_precise_errors(tmp_path, old, new, key, words):
    assert old in GOOD
    e = _err(tmp_path, GOOD.replace(old, new, 1))
    assert e.key_path == key, str(e)
    assert words in str(e)
    assert "rules.yaml" in str(e) and "expected" in str(e)


def test_yaml_error_and_missing_file(tmp_path):
    e = _err(tmp_path, "cara_rules: 1\nrules: [\n")
    assert "YAML syntax error" in str(e) and e.line is not None
    with pytest.raises(RuleError, match="nope.yaml: file not found.*expected an existing rule file"):
        load_rules(tmp_path / "nope.yaml")


def test_null_fact_without_guard_is_a_rule_error_at_evaluation(tmp_path):
    rs = load_rules(_write(tmp_path, GOOD.replace('tcp_speed > 0.5"', 'min_gap_mm < 100"')))
    rec = zone_record(CELL, ZoneFacts("z", "r", "impact", ("chest",), ("op",)))
    with pytest.raises(RuleError) as ei:
        rs.evaluate(rec)
    assert ei.value.key_path == "rules[0].when" and "guard nullable facts" in str(ei.value)


def test_expressions_are_never_evaluated_as_python(tmp_path):
    e = _err(tmp_path, GOOD.replace('tcp_speed > 0.5"', "__import__('os').system('true')\""))
    assert e.key_path == "rules[0].when"


def test_rules_and_risk_import_no_geometry_or_engine_module():
    import subprocess
    import sys

    code = (
        "import sys, cara.risk, cara.rules; "
        "bad = sorted({m.split('.')[0] for m in sys.modules} & "
        "{'numpy', 'shapely', 'trimesh', 'pinocchio', 'mujoco', 'fcl', 'torch'}); "
        "print(','.join(bad))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""
