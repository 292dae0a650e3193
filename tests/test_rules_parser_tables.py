"""rule-engine's parse tables are read from cara's data file, and only when they fit."""

import json
import subprocess
import sys

from cara.rules import parser_tables


def test_committed_tables_match_the_installed_grammar():
    doc = json.loads(parser_tables.TABLES_FILE.read_text(encoding="utf-8"))
    now = parser_tables.current_tables()
    assert doc["signature"] == now["signature"]
    assert doc["action"] == now["action"] and doc["goto"] == now["goto"]
    assert doc["productions"] == now["productions"]


def test_a_fresh_import_uses_the_tables_and_parses_like_the_built_parser():
    code = (
        "import cara.rules.engine as e, cara.rules.parser_tables as p; "
        'r = e.rule_engine.Rule(\'a > 1 and b in ["x", "y"] and not c\'); '
        "print(p.USED_TABLES, r.matches({'a': 2, 'b': 'y', 'c': False}), "
        "r.matches({'a': 2, 'b': 'z', 'c': False}), r.matches({'a': 1, 'b': 'x', 'c': False}))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["True", "True", "False", "False"]
    assert "parsetab" not in " ".join(sys.modules)


def test_tables_with_another_signature_are_not_used(tmp_path):
    doc = json.loads(parser_tables.TABLES_FILE.read_text(encoding="utf-8"))
    doc["signature"] += " changed grammar"
    bad = tmp_path / "tables.json"
    bad.write_text(json.dumps(doc), encoding="utf-8")
    code = (
        "import sys, pathlib, importlib.util as u; "
        f"spec = u.spec_from_file_location('pt', {str(parser_tables.__file__)!r}); "
        "m = u.module_from_spec(spec); spec.loader.exec_module(m); "
        f"m.TABLES_FILE = pathlib.Path({str(bad)!r}); re = m.import_rule_engine(); "
        "print(m.USED_TABLES, re.Rule('a > 1').matches({'a': 2}))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "True"]
