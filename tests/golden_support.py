"""Golden files that pin cara's observable behaviour across refactors (issue #16).

Three kinds, each computed by the public API exactly as a user gets it:

* ``assessment/<layout>.json``: the assessment document of every bundled layout
  (``layouts/*.yaml``) without its time stamp (``generated``), the checkout's own folder
  written ``<root>``;
* ``envs.npz``: observations, rewards, costs and minimum distances of the built-in UR5, Fetch
  and Panda cells and of the UR5 workbench layout's env, for fixed seeds and fixed seeded actions;
* ``scenarios.json``: the sha256 of the bytes of ``cara scenarios`` files (train, validation).

A refactor must leave them equal (floats to a relative 1e-9). A change of behaviour updates them
on purpose, in a commit that says why::

    python tests/golden_support.py --update        # rewrites tests/data/golden/
"""

from __future__ import annotations

import hashlib
import json
import math
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
GOLDEN = ROOT / "tests" / "data" / "golden"
LAYOUTS = sorted((ROOT / "layouts").glob("*.yaml"))
#: keys of the document that change from run to run
VOLATILE = ("generated",)

#: (name, how the env is built); built-in cells by robot id, layouts by file
ENV_CASES = (
    ("ur5_static3", {"robot": "ur5", "n_obstacles": 3}),
    ("fetch_static3", {"robot": "fetch", "n_obstacles": 3}),
    ("panda_static3", {"robot": "panda", "n_obstacles": 3}),
    ("ur5_dynamic1", {"robot": "ur5", "n_obstacles": 1, "dynamic": True}),
    ("layout_ur5_workbench", {"layout": "layouts/ur5_workbench.yaml", "n_obstacles": 3}),
)
ENV_SEEDS = (0, 1)
ENV_STEPS = 12

#: (name, cara scenarios arguments after the layout)
SCENARIO_CASES = (
    (
        "ur5_workbench_train",
        ["layouts/ur5_workbench.yaml", "--split", "train", "-n", "8", "--seed", "3"],
    ),
    (
        "ur5_workbench_validation",
        ["layouts/ur5_workbench.yaml", "--split", "validation", "--seed", "0"],
    ),
)


def assessment_document(layout: Path) -> dict:
    """The assessment.json document of ``layout`` as ``cara assess`` writes it, minus VOLATILE."""
    from cara.pipeline import assess, write_outputs

    with tempfile.TemporaryDirectory() as tmp:
        paths = write_outputs(assess(layout), tmp)
        text = Path(paths["assessment"]).read_text()
    # the document names files by absolute path: compare them relative to the checkout
    doc = json.loads(text.replace(json.dumps(str(ROOT))[1:-1], "<root>"))
    for key in VOLATILE:
        doc.pop(key, None)
    return doc


def env_trace(case: dict) -> dict[str, np.ndarray]:
    """Observation, reward, cost and min-distance trace of one env case (arrays by key)."""
    from cara.envs.safe_reach import SafeReachEnv

    kw = dict(case)
    layout = kw.pop("layout", None)
    env = SafeReachEnv.from_layout(ROOT / layout, **kw) if layout else SafeReachEnv(**kw)
    out: dict[str, list] = {}
    try:
        for seed in ENV_SEEDS:
            obs, _ = env.reset(seed=seed)
            rng = np.random.default_rng(1000 + seed)
            rows = [np.concatenate([obs[k].ravel() for k in sorted(obs)])]
            scalars = []
            for _ in range(ENV_STEPS):
                action = rng.uniform(-1.0, 1.0, size=env.action_space.shape)
                obs, reward, term, trunc, info = env.step(action)
                rows.append(np.concatenate([obs[k].ravel() for k in sorted(obs)]))
                scalars.append(
                    [
                        float(reward),
                        float(term),
                        float(trunc),
                        float(info.get("cost", np.nan)),
                        float(info.get("min_obstacle_distance_m", np.nan)),
                    ]
                )
            out.setdefault("obs", []).append(np.array(rows))
            out.setdefault("scalars", []).append(np.array(scalars))
    finally:
        env.close()
    return {k: np.stack(v) for k, v in out.items()}


def scenario_sha256(args: list[str]) -> str:
    """sha256 of the file ``cara scenarios ARGS -o FILE`` writes."""
    from cara.cli import main

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "s.npz"
        argv = [args[0] if Path(args[0]).is_absolute() else str(ROOT / args[0]), *args[1:]]
        code = main(["scenarios", *argv, "-o", str(path)])
        if code not in (0, None):
            raise RuntimeError(f"cara scenarios {' '.join(args)} exited {code}")
        return hashlib.sha256(path.read_bytes()).hexdigest()


def diff(a, b, path: str = "$", rel: float = 1e-9) -> list[str]:
    """Differences between two JSON values (floats to ``rel``), as 'path: a != b' lines."""
    if isinstance(a, dict) and isinstance(b, dict):
        out = [f"{path}.{k}: missing after" for k in a if k not in b]
        out += [f"{path}.{k}: new" for k in b if k not in a]
        for k in a:
            if k in b:
                out += diff(a[k], b[k], f"{path}.{k}", rel)
        return out
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return [f"{path}: length {len(a)} != {len(b)}"]
        return [
            d
            for i, (x, y) in enumerate(zip(a, b, strict=True))
            for d in diff(x, y, f"{path}[{i}]", rel)
        ]
    num = (int, float)
    if (
        isinstance(a, num)
        and isinstance(b, num)
        and not isinstance(a, bool)
        and not isinstance(b, bool)
    ):
        if math.isclose(a, b, rel_tol=rel, abs_tol=1e-12):
            return []
        return [f"{path}: {a!r} != {b!r}"]
    return [] if a == b else [f"{path}: {a!r} != {b!r}"]


def update() -> None:
    """Rewrite every golden file from the current code."""
    from cara.io import atomic_write_json, atomic_write_npz

    for layout in LAYOUTS:
        atomic_write_json(
            GOLDEN / "assessment" / f"{layout.stem}.json", assessment_document(layout)
        )
        print("assessment", layout.name, flush=True)
    arrays = {}
    for name, case in ENV_CASES:
        for key, arr in env_trace(case).items():
            arrays[f"{name}/{key}"] = arr
        print("env", name, flush=True)
    atomic_write_npz(GOLDEN / "envs.npz", arrays)
    atomic_write_json(
        GOLDEN / "scenarios.json", {name: scenario_sha256(args) for name, args in SCENARIO_CASES}
    )
    print("scenarios", flush=True)


if __name__ == "__main__":
    if sys.argv[1:] != ["--update"]:
        sys.exit("usage: python tests/golden_support.py --update")
    update()
