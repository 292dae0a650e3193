"""The expert rule engine: rules are data (YAML) whose ``when`` conditions are expressions of
the ``rule-engine`` language over the fact record of one hazard zone (:data:`FACT_FIELDS`).
Nothing is ever ``eval``-ed.

Rule file format (``cara_rules: 1``)::

    cara_rules: 1
    rules:
      - id: HZ-HEAD-01                # unique, letters, digits, - _ .
        when: "head_face_exposed"     # rule-engine expression over the fact record
        standard: ISO/TS 15066:2016   # the standard and clause the rule implements
        clause: "5.5.5.4, A.3.2"
        text: "Contact with the head or face is never acceptable in $zone_id"
        sets: {severity: irreversible_major}     # optional ISO 12100 element determinations
        recommend: [ssm]              # optional measure kinds (see MEASURE_KINDS)
        phase: both                   # before | after | both (default both)

``text`` may name facts as ``$name`` (``string.Template``; no other formatting).
"""

from __future__ import annotations

import re
import string
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any

from cara.config import parse_key_path, read_yaml_document
from cara.errors import RuleError
from cara.records import Record
from cara.risk.elements import SCALES
from cara.rules.parser_tables import import_rule_engine
from cara.rules.record import FACT_FIELDS

# rule-engine with its parse tables read from data (not rebuilt at every import)
rule_engine = import_rule_engine()

__all__ = [
    "MEASURE_KINDS",
    "Rule",
    "RuleSet",
    "Finding",
    "load_rules",
    "builtin_rules",
    "BUILTIN_DIR",
]

MEASURE_KINDS: tuple[str, ...] = ("ssm", "pfl", "guard", "axis_limits", "reduced_speed")
PHASES: tuple[str, ...] = ("before", "after", "both")
BUILTIN_DIR = Path(__file__).resolve().parent / "builtin"
_ID = re.compile(r"^[A-Za-z][A-Za-z0-9_.\-]*$")
_KEYS = ("id", "when", "standard", "clause", "text", "sets", "recommend", "phase", "title")
_REQUIRED = ("id", "when", "standard", "clause", "text")

_TYPES = {
    "string": rule_engine.DataType.STRING,
    "float": rule_engine.DataType.FLOAT,
    "boolean": rule_engine.DataType.BOOLEAN,
    "array": rule_engine.DataType.ARRAY(rule_engine.DataType.STRING),
}


def _context() -> rule_engine.Context:
    types = {name: _TYPES[t] for name, (t, _) in FACT_FIELDS.items()}
    return rule_engine.Context(
        type_resolver=rule_engine.type_resolver_from_dict(types), resolver=_resolve
    )


def _resolve(thing: Any, name: str) -> Any:
    # ``thing`` is a _Tracking record: it records which facts an expression read.
    return thing.get(name)


class _Tracking(dict):
    def __init__(self, record: dict[str, Any]):
        super().__init__(record)
        self.read: dict[str, Any] = {}

    def get(self, name: str, default: Any = None) -> Any:
        value = super().get(name, default)
        self.read[name] = list(value) if isinstance(value, tuple) else value
        return value


@dataclass(frozen=True)
class Rule:
    """One parsed rule; ``file`` and ``index`` say where it came from."""

    id: str
    when: str
    standard: str
    clause: str
    text: str
    sets: MappingProxyType
    recommend: tuple[str, ...]
    phase: str
    file: str
    index: int
    line: int | None
    compiled: Any = field(repr=False, compare=False)


@dataclass(frozen=True)
class Finding(Record):
    """A rule that fired on one hazard zone: ``rule`` id, the ``standard`` and ``clause`` it
    implements, ``facts`` (the fact values its expression read), ``hazard_zone``, ``text``,
    ``sets`` and ``recommend`` copied from the rule, ``phase``, ``source`` (file of the rule)."""

    rule: str
    standard: str
    clause: str
    facts: MappingProxyType
    hazard_zone: str
    text: str
    sets: MappingProxyType
    recommend: tuple[str, ...]
    phase: str
    source: str


@dataclass(frozen=True)
class RuleSet:
    """An ordered, validated collection of rules (ids unique across files)."""

    rules: tuple[Rule, ...]

    def __add__(self, other: RuleSet) -> RuleSet:
        return _merge((self, other))

    def evaluate(self, record: dict[str, Any]) -> tuple[Finding, ...]:
        """Findings of every rule whose ``when`` holds on ``record`` (see
        :func:`cara.rules.record.zone_record`) and whose phase matches ``record['phase']``."""
        out = []
        for r in self.rules:
            if r.phase not in ("both", record["phase"]):
                continue
            tracked = _Tracking(record)
            try:
                hit = r.compiled.matches(tracked)
            except rule_engine.EngineError as exc:
                raise RuleError(
                    f"rule {r.id!r} cannot be evaluated on zone {record['zone_id']!r}: "
                    f"{exc.message}",
                    file=r.file,
                    key_path=f"rules[{r.index}].when",
                    line=r.line,
                    found=f"{r.when!r} with facts {tracked.read}",
                    expected="an expression valid for these facts (guard nullable facts, "
                    "e.g. 'clamping and min_gap_mm < 100')",
                ) from None
            if not hit:
                continue
            text = string.Template(r.text).safe_substitute(
                {k: (", ".join(v) if isinstance(v, tuple) else v) for k, v in record.items()}
            )
            out.append(
                Finding(
                    r.id,
                    r.standard,
                    r.clause,
                    MappingProxyType(dict(tracked.read)),
                    record["zone_id"],
                    text,
                    r.sets,
                    r.recommend,
                    record["phase"],
                    r.file,
                )
            )
        return tuple(out)


def _merge(sets) -> RuleSet:
    seen: dict[str, Rule] = {}
    for rs in sets:
        for r in rs.rules:
            if r.id in seen:
                o = seen[r.id]
                raise RuleError(
                    f"duplicate rule id {r.id!r}",
                    file=r.file,
                    key_path=f"rules[{r.index}].id",
                    line=r.line,
                    found=repr(r.id),
                    expected=f"an id not used already (first defined in {o.file} rules[{o.index}])",
                )
            seen[r.id] = r
    return RuleSet(tuple(seen.values()))


def _syntax_position(exc: rule_engine.RuleSyntaxError, expr: str) -> str:
    tok = getattr(exc, "token", None)
    if tok is None:
        return f"{expr!r} (unexpected end of the expression)"
    pos = getattr(tok, "lexpos", 0)
    return f"{expr!r} at position {pos + 1} ({tok.value!r}):\n    {expr}\n    {' ' * pos}^"


def load_rules(path: str | Path) -> RuleSet:
    """Load and validate one rule file. Raises :class:`cara.errors.RuleError` naming the file,
    the key path (``rules[3].when``), the line, what was found and what was expected."""
    path = Path(path)  # as given: rules name their file in findings
    ydoc = read_yaml_document(path, RuleError, what="rule file")[1]
    doc = ydoc.data

    def err(key: str, message: str, found: Any, expected: str) -> RuleError:
        return RuleError(
            message,
            file=path,
            key_path=key,
            line=ydoc.line(parse_key_path(key)),
            found=found,
            expected=expected,
        )

    if not isinstance(doc, dict):
        raise err(
            "",
            "a rule file must be a mapping",
            type(doc).__name__,
            "cara_rules: 1 and rules: [...]",
        )
    unknown = sorted(set(doc) - {"cara_rules", "rules"})
    if unknown:
        raise err(unknown[0], "unknown top-level key", repr(unknown[0]), "cara_rules, rules")
    if doc.get("cara_rules") != 1:
        raise err("cara_rules", "unsupported rule-file version", repr(doc.get("cara_rules")), "1")
    items = doc.get("rules")
    if not isinstance(items, list):
        raise err("rules", "rules must be a list", type(items).__name__, "a list of rules")
    ctx = _context()
    parsed = []
    for i, item in enumerate(items):
        kp = f"rules[{i}]"
        if not isinstance(item, dict):
            raise err(kp, "a rule must be a mapping", repr(item), f"keys {_KEYS}")
        for k in item:
            if k not in _KEYS:
                raise err(f"{kp}.{k}", "unknown rule key", repr(k), f"one of {', '.join(_KEYS)}")
        for k in _REQUIRED:
            if k not in item:
                raise err(
                    kp,
                    f"missing required key {k!r}",
                    f"keys {sorted(item)}",
                    f"all of {', '.join(_REQUIRED)}",
                )
            if not isinstance(item[k], str) or not item[k].strip():
                raise err(
                    f"{kp}.{k}",
                    f"{k} must be a non-empty string",
                    repr(item[k]),
                    "a non-empty string",
                )
        if not _ID.match(item["id"]):
            raise err(
                f"{kp}.id",
                "bad rule id",
                repr(item["id"]),
                "letters, digits, '-', '_', '.', starting with a letter",
            )
        sets = item.get("sets") or {}
        if not isinstance(sets, dict):
            raise err(
                f"{kp}.sets", "sets must be a mapping", repr(sets), f"keys from {sorted(SCALES)}"
            )
        for k, v in sets.items():
            if k not in SCALES:
                raise err(
                    f"{kp}.sets.{k}",
                    "unknown risk element",
                    repr(k),
                    f"one of {', '.join(sorted(SCALES))}",
                )
            if v not in SCALES[k]:
                raise err(
                    f"{kp}.sets.{k}",
                    f"unknown {k} value",
                    repr(v),
                    f"one of {', '.join(SCALES[k])}",
                )
        rec = item.get("recommend") or []
        if not isinstance(rec, list) or any(m not in MEASURE_KINDS for m in rec):
            raise err(
                f"{kp}.recommend",
                "unknown measure kind",
                repr(rec),
                f"a list of {', '.join(MEASURE_KINDS)}",
            )
        phase = item.get("phase", "both")
        if phase not in PHASES:
            raise err(f"{kp}.phase", "unknown phase", repr(phase), f"one of {', '.join(PHASES)}")
        expr = item["when"]
        try:
            compiled = rule_engine.Rule(expr, context=ctx)
        except rule_engine.RuleSyntaxError as exc:
            raise err(
                f"{kp}.when",
                "syntax error in the expression",
                _syntax_position(exc, expr),
                "a rule-engine expression, e.g. \"zone_type == 'impact' and tcp_speed > 0.25\"",
            ) from None
        except rule_engine.SymbolResolutionError as exc:
            hint = (
                f" (did you mean {exc.suggestion!r}?)" if getattr(exc, "suggestion", None) else ""
            )
            raise err(
                f"{kp}.when",
                f"unknown fact {exc.symbol_name!r}{hint}",
                repr(expr),
                f"a fact name, one of: {', '.join(FACT_FIELDS)}",
            ) from None
        except rule_engine.EngineError as exc:
            raise err(
                f"{kp}.when",
                f"invalid expression: {exc.message}",
                repr(expr),
                "operands of matching types (see the fact list in docs/risk-and-measures.md)",
            ) from None
        parsed.append(
            Rule(
                item["id"],
                expr,
                item["standard"],
                item["clause"],
                item["text"],
                MappingProxyType(dict(sets)),
                tuple(rec),
                phase,
                str(path),
                i,
                ydoc.line(("rules", i)),
                compiled,
            )
        )
    return _merge([RuleSet(tuple(parsed))])


def builtin_rules() -> RuleSet:
    """cara's built-in rule set (every ``cara/rules/builtin/*.yaml``, in file-name order)."""
    return _merge([load_rules(p) for p in sorted(BUILTIN_DIR.glob("*.yaml"))])
