"""Print the "bad input" section of docs/qa.md (issue #14): every bad input tried, the command
and its exact message (paths shown relative to a scratch folder).

    python tools/qa_bad_inputs.py > /tmp/bad_inputs.md
"""

import contextlib
import copy
import io
import shutil
import tempfile
from pathlib import Path

import yaml

from cara.cli import main
from cara.config.yamlsource import parse_yaml

Q = Path(tempfile.mkdtemp(prefix="cara-qa-"))
R = Path(__file__).resolve().parents[1]
shutil.copytree(R / "layouts/meshes", Q / "meshes")
shutil.copytree(R / "tests/data/heldout/models", Q / "models")
shutil.copytree(R / "tests/data/heldout/meshes", Q / "hmeshes")
UR5 = (R / "layouts/ur5_workbench.yaml").read_text()
BASE = parse_yaml(UR5)[0].data


def dump(name, doc):
    p = Q / name
    p.write_text(yaml.safe_dump(doc, sort_keys=False))
    return p


def text(name, t):
    p = Q / name
    p.write_text(t)
    return p


def run(argv):
    o, e = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(o), contextlib.redirect_stderr(e):
        rc = main(argv)
    return rc, o.getvalue(), e.getvalue()


cases = []


def case(title, argv, show="err"):
    rc, out, err = run([str(a) for a in argv])
    msg = (
        err
        if show == "err"
        else "\n".join(out.splitlines()[:4])
        if show == "head"
        else "\n".join(
            ln
            for ln in out.splitlines()
            if ln.startswith("  ") and ("has no tool" in ln or "overlaps" in ln or "reach" in ln)
        )
        or out
    )
    cases.append(
        (
            title,
            " ".join(str(a).replace(f"{Q}/", "").replace(f"{R}/", "") for a in argv),
            rc,
            msg.replace(f"{Q}/", "").replace(f"{R}/", "").rstrip(),
        )
    )


bomb = ["cara: 1", 'l0: &l0 ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]'] + [
    f"l{k}: &l{k} [" + ", ".join([f"*l{k - 1}"] * 9) + "]" for k in range(1, 9)
]
case(
    "billion laughs (9 levels of 9 aliases, 10^9 values)",
    ["check", text("bomb.yaml", "\n".join(bomb) + "\n")],
)
case("an alias inside its own anchor", ["check", text("cycle.yaml", "cara: 1\na: &a [1, *a]\n")])
case(
    "200 levels of nested lists",
    ["check", text("deep.yaml", "cara: 1\nx: " + "[" * 200 + "]" * 200 + "\n")],
)
case(
    "a list of 200,000 numbers",
    ["check", text("huge.yaml", "cara: 1\nx: [" + ", ".join(["0"] * 200000) + "]\n")],
)
fine = UR5.replace("resolution: 0.02", "resolution: 0.001")
text("fine.yaml", fine)
case("`assessment.resolution: 0.001`", ["assess", Q / "fine.yaml", "-o", Q / "out"])
case(
    "`assessment.resolution: 0.004`",
    [
        "assess",
        text("fine4.yaml", UR5.replace("resolution: 0.02", "resolution: 0.004")),
        "-o",
        Q / "out",
    ],
)
case(
    "`--resolution 0.03 --max-memory 300M`",
    [
        "assess",
        R / "layouts/ur5_workbench.yaml",
        "--resolution",
        "0.03",
        "--max-memory",
        "300M",
        "-o",
        Q / "out",
    ],
)
case(
    "`--fail-on x`", ["assess", R / "layouts/ur5_workbench.yaml", "--fail-on", "x", "-o", Q / "out"]
)
case(
    "`--fail-on SIL 2` on an iso13849 layout",
    ["assess", R / "layouts/ur5_workbench.yaml", "--fail-on", "SIL 2", "-o", Q / "out"],
)
case(
    "`--max-memory lots`",
    ["assess", R / "layouts/ur5_workbench.yaml", "--max-memory", "lots", "-o", Q / "out"],
)
case(
    "`--resolution 0`",
    ["assess", R / "layouts/ur5_workbench.yaml", "--resolution", "0", "-o", Q / "out"],
)
(Q / "a_file").write_text("x")
case("`-o` naming a file", ["assess", R / "layouts/ur5_workbench.yaml", "-o", Q / "a_file"])
cu = (
    (R / "tests/data/heldout/custom_urdf.yaml")
    .read_text()
    .replace("meshes/press.stl", "hmeshes/press.stl")
)
case(
    "unknown joint in `joint_limits` (`cara check`)",
    [
        "check",
        text(
            "joint.yaml",
            cu.replace(
                "    payload: 0.2", "    payload: 0.2\n    joint_limits: {no_such_joint: [-10, 10]}"
            ),
        ),
    ],
)
shutil.copytree(Q / "models", Q / "models2")
(Q / "models2/qa_arm/meshes/fore.stl").unlink()
case(
    "URDF whose mesh is missing (`cara check`)",
    [
        "check",
        text(
            "nomesh.yaml",
            cu.replace("models/", "models2/").replace(
                "package_dirs: [models]", "package_dirs: [models2]"
            ),
        ),
    ],
)
d = copy.deepcopy(BASE)
d["robots"][0]["base"]["xyz"] = [0.6, 0.0, 0.5]
case("robot base inside its table", ["check", dump("intable.yaml", d)])
d = copy.deepcopy(BASE)
d["robots"][0]["base"]["xyz"] = [5.0, 0.0, 0.0]
case("robot base outside the floor", ["check", dump("outside.yaml", d)])
d = copy.deepcopy(BASE)
d["human_access"]["areas"][0]["polygon"] = [[0.0, -1.4], [1.2, -1.4], [1.2, 0.0], [0.0, 0.0]]
case("area overlapping the workbench (warning)", ["check", dump("overlap.yaml", d)], show="out")
d = copy.deepcopy(BASE)
d["tasks"][0]["region"]["box"]["xyz"] = [2.2, 1.2, 0.3]
case("task region out of reach (warning)", ["check", dump("far_task.yaml", d)], show="out")
d = copy.deepcopy(BASE)
del d["robots"][0]["tool"]
case("robot without a tool (warning)", ["check", dump("notool.yaml", d)], show="out")
d = copy.deepcopy(BASE)
d["objects"][1]["mesh"]["file"] = "x" * 300
case(
    "a 300-character mesh file name (found by the fuzz test: was exit 3, OSError)",
    ["check", dump("longname.yaml", d)],
)
case(
    "`cara diff` of two assessments that differ (was exit 0)",
    [
        "diff",
        R / "tests/data/golden/assessment/ur5_safety_chain.json",
        R / "tests/data/golden/assessment/ur5_safety_chain_pl_e.json",
    ],
    show="head",
)
for title, cmd, rc, msg in cases:
    print(f"### {title}\n`cara {cmd}` → exit {rc}\n```\n{msg}\n```\n")
shutil.rmtree(Q, ignore_errors=True)
