"""The ``cara robots`` command."""

from __future__ import annotations

import json

from cara.cli import main


def test_cara_robots_table(capsys):
    assert main(["robots"]) == 0
    out = capsys.readouterr().out
    lines = out.splitlines()
    assert lines[0].split()[:3] == ["id", "source", "DOF"]
    rows = {line.split()[0]: line for line in lines[2:7]}
    assert set(rows) == {"ur3", "ur5", "ur10", "panda", "fetch"}
    assert rows["ur5"].split()[1:4] == ["example-robot-data", "6", "0.85"]
    assert (
        rows["panda"].split()[2] == "7" and rows["fetch"].split()[2] == "8"
    )  # 7 arm joints + torso lift
    assert "(default)" in rows["ur5"]  # stop data are cara defaults


def test_cara_robots_json(capsys):
    assert main(["robots", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    models = {m["id"]: m for m in doc["models"]}
    assert models["ur10"]["datasheet"]["payload"]["value"] == 10.0
    assert models["ur5"]["flange"] == "tool0"
    for m in models.values():
        for key in ("reach", "payload", "max_tcp_speed", "stop_time", "stop_distance"):
            fig = m["datasheet"][key]
            assert fig["source"] and fig["value"] > 0
            if fig["default"]:
                assert fig["source"].startswith("cara default")
