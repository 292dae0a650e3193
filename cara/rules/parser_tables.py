"""``rule_engine`` imported with its LALR parse tables read from data instead of rebuilt.

``rule-engine`` builds its parser (PLY LALR tables, about 0.5 s) at every import, when its
``Rule`` class is created. PLY can read prebuilt tables instead; it looks them up as the module
``rule_engine.parser.parsetab`` and uses them only when their *signature* (start symbol,
precedence, tokens and every grammar rule's text) equals the grammar it is building, so a
changed grammar (another rule-engine version) is rebuilt as before, never parsed with stale
tables. cara keeps the tables as plain JSON data (:data:`TABLES_FILE`, no code is executed
and nothing is unpickled): they are put in ``sys.modules`` as a module object holding only
data for the duration of the import, then removed.

``import_rule_engine()`` returns the ``rule_engine`` module; :data:`USED_TABLES` says whether
the tables were used. ``python -m cara.rules.parser_tables`` rewrites :data:`TABLES_FILE`
for the installed rule-engine (tests check that it matches).
"""

from __future__ import annotations

import json
import sys
import types
from pathlib import Path

__all__ = ["TABLES_FILE", "import_rule_engine", "current_tables", "USED_TABLES"]

TABLES_FILE = Path(__file__).resolve().parents[1] / "data" / "rule_engine_tables.json"
_TABMODULE = "rule_engine.parser.parsetab"

#: Whether the last :func:`import_rule_engine` used the tables of :data:`TABLES_FILE`.
USED_TABLES = False


def _tables_module() -> types.ModuleType | None:
    try:
        doc = json.loads(TABLES_FILE.read_text(encoding="utf-8"))
        mod = types.ModuleType(_TABMODULE)
        mod._tabversion = doc["tabversion"]
        mod._lr_method = doc["method"]
        mod._lr_signature = doc["signature"]
        mod._lr_action = {int(k): v for k, v in doc["action"].items()}
        mod._lr_goto = {int(k): v for k, v in doc["goto"].items()}
        mod._lr_productions = [tuple(p) for p in doc["productions"]]
    except (OSError, ValueError, KeyError, TypeError, AttributeError):
        return None
    return mod


def import_rule_engine() -> types.ModuleType:
    """``import rule_engine`` with the parse tables of :data:`TABLES_FILE` when they fit."""
    global USED_TABLES
    if "rule_engine" in sys.modules:
        return sys.modules["rule_engine"]
    mod = _tables_module()
    if mod is not None:
        sys.modules[_TABMODULE] = mod
    try:
        import rule_engine
        from rule_engine.engine.rule import Rule
    finally:
        sys.modules.pop(_TABMODULE, None)
    USED_TABLES = mod is not None and _uses(Rule.parser._parser, mod)
    return rule_engine


def _uses(parser, mod) -> bool:
    # PLY keeps the table object it read; a rebuilt parser has its own (equal or not)
    return parser.action is mod._lr_action


def current_tables() -> dict:
    """The tables and signature of the installed rule-engine's grammar (JSON-able)."""
    from rule_engine._vendor.ply import yacc
    from rule_engine.engine.rule import Rule

    module = Rule.parser
    pdict = {k: getattr(module, k) for k in dir(module)}
    pdict.setdefault("__file__", sys.modules[pdict["__module__"]].__file__)
    info = yacc.ParserReflect(pdict, log=yacc.NullLogger())
    info.get_all()
    p = Rule.parser._parser
    return {
        "about": "PLY LALR tables of rule-engine's grammar (data; see cara/rules/parser_tables.py)",
        "tabversion": yacc.__tabversion__,
        "method": "LALR",
        "signature": info.signature(),
        "action": {str(k): v for k, v in p.action.items()},
        "goto": {str(k): v for k, v in p.goto.items()},
        "productions": [
            [m.str, m.name, m.len, m.func, Path(m.file).name if m.file else None, m.line]
            for m in p.productions
        ],
    }


if __name__ == "__main__":
    from cara.io import atomic_write_text

    doc = current_tables()
    atomic_write_text(TABLES_FILE, json.dumps(doc, separators=(",", ":"), sort_keys=True) + "\n")
    print(f"wrote {TABLES_FILE} ({len(doc['action'])} states)")
