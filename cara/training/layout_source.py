"""Training on a layout: the env of a layout's robot and task, its scenarios from the layout's
hazard zones (``env.layout`` in a training config).

:func:`ensure_assessment` finds the ``cara assess`` outputs of the layout in its default folder
(``reports/<layout stem>/``, relative to the working folder, as ``cara assess`` writes them)
and reuses them when their ``layout.sha256`` is the layout file's; otherwise it runs the
assessment and writes them there (the same files ``cara assess LAYOUT`` writes). Its
``zones.npz`` (reach and hazard-zone grids) makes the
:class:`cara.scenarios.ScenarioContext` (:func:`cara.commands.scenarios.layout_context`: the
access areas, the hazard zones, the layout env's home keep-out and winnability check).

The training episodes are a seeded set of ``env.layout_scenarios`` (default
``TRAIN_SCENARIOS``) scenarios of the strategy (default
``human``: a person in every scenario walking at random through the access areas, half of them
reaching into, leaning over or rushing at a hazard zone -- the seed paper's final experiment;
up to three boxes, half of them moving) drawn by :func:`cara.scenarios.generate` (split
``train``); the env draws one of them at random per episode. The validation episodes are the
strategy's 5 cm validation grid (``validation`` split) at evenly spaced indices, as
``cara verify`` takes them. Both are made once per process and key (cached).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from cara.errors import ConfigError

__all__ = [
    "TRAIN_SCENARIOS",
    "LayoutSource",
    "assessment_folder",
    "ensure_assessment",
    "layout_env",
    "layout_validation",
    "layout_source",
]

#: Scenarios of the training set drawn once per run (about 15 s of generation on one core).
TRAIN_SCENARIOS = 20_000


@dataclass(frozen=True)
class LayoutSource:
    """Where a layout run's scenarios come from.

    layout : the layout file (absolute); sha256 : its bytes' hash; assessment : the ``cara
    assess`` folder used (``assessment.json``, ``zones.npz``); reused : whether it was up to
    date (else it was computed by this run); robot, task : the ids (None: the layout's only
    task and its robot); strategy : the scenario strategy.
    """

    layout: str
    sha256: str
    assessment: str
    reused: bool
    robot: str | None
    task: str | None
    strategy: str


def assessment_folder(layout: str | Path) -> Path:
    """``reports/<layout stem>/``: where ``cara assess LAYOUT`` writes by default."""
    return Path("reports") / Path(layout).stem


def _up_to_date(folder: Path, sha: str) -> bool:
    """Whether ``folder`` holds a readable assessment of the layout bytes ``sha`` and its
    ``zones.npz`` (an unreadable or foreign one is assessed again, not an error)."""
    from cara.errors import CaraError
    from cara.report.outputs import read_outputs

    try:
        outputs = read_outputs(folder / "assessment.json", folder / "zones.npz")
    except CaraError:
        return False
    return outputs.document["layout"]["sha256"] == sha


def ensure_assessment(layout: str | Path, *, log=print) -> tuple[Path, bool]:
    """``(folder, reused)``: the layout's ``cara assess`` folder, reused when its assessment is
    of the layout's current bytes (sha256), else assessed now and written there."""
    from cara.layout import load_layout

    loaded = load_layout(layout)
    folder = assessment_folder(layout)
    if _up_to_date(folder, loaded.sha256):
        log(f"hazard zones: reusing {folder} (layout sha256 {loaded.sha256[:12]})")
        return folder, True
    from cara.pipeline import assess, write_outputs

    log(f"hazard zones: assessing {layout} -> {folder} (no up-to-date cara assess output)")
    write_outputs(assess(loaded.path), folder)
    return folder, False


def layout_source(env_cfg, config_file: str | Path | None = None, *, log=print) -> LayoutSource:
    """The :class:`LayoutSource` of a training config's ``env`` (with ``layout`` set; a
    relative path is relative to the config file), assessing the layout if needed."""
    from cara.layout import load_layout

    path = Path(env_cfg.layout)
    if not path.is_absolute() and config_file is not None:
        path = Path(config_file).parent / path
    if not path.is_file():
        raise ConfigError(
            "layout file not found",
            file=config_file,
            key_path="env.layout",
            found=str(env_cfg.layout),
            expected="a layout file (relative to the training config)",
        )
    folder, reused = ensure_assessment(path, log=log)
    strategy = env_cfg.strategy or ("human" if env_cfg.human else "static3")
    return LayoutSource(
        layout=str(path.resolve()),
        sha256=load_layout(path).sha256,
        assessment=str(folder.resolve()),
        reused=reused,
        robot=env_cfg.robot,
        task=env_cfg.task,
        strategy=strategy,
    )


@lru_cache(maxsize=4)
def _context(layout: str, robot: str | None, task: str | None, zones: str):
    from cara.commands.scenarios import layout_context
    from cara.layout import load_layout

    loaded = load_layout(layout)
    ctx, probe = layout_context(loaded, robot, task, zones)
    probe.close()
    return loaded, ctx


def _checked(src: LayoutSource):
    loaded, ctx = _context(src.layout, src.robot, src.task, str(Path(src.assessment) / "zones.npz"))
    if loaded.sha256 != src.sha256:
        raise ConfigError(
            "the layout changed during the run",
            file=src.layout,
            key_path="env.layout",
            found=f"sha256 {loaded.sha256[:12]}",
            expected=f"sha256 {src.sha256[:12]} (restart the run)",
        )
    return loaded, ctx


@lru_cache(maxsize=2)
def _train_set(src: LayoutSource, seed: int, n: int):
    from cara.scenarios import generate

    _, ctx = _checked(src)
    return generate(ctx, src.strategy, "train", n, seed)


def layout_env(src: LayoutSource, config, *, seed: int = 0, n: int = TRAIN_SCENARIOS):
    """A training env of the layout's robot and task (``config``: its
    :class:`cara.envs.EnvConfig`) on the seeded training set (``n`` scenarios, seed ``seed``)."""
    from cara.envs import SafeReachEnv

    loaded, ctx = _checked(src)
    return SafeReachEnv.from_layout(
        loaded,
        robot=ctx.robot_id,
        task=ctx.task_id,
        config=config,
        scenarios=_train_set(src, int(seed), int(n)),
    )


def layout_validation(src: LayoutSource, strategy: str | None, episodes: int, seed: int) -> list:
    """``episodes`` scenarios of the layout's validation split (the strategy's 5 cm goal grid,
    seed ``seed``) at evenly spaced indices (all when ``episodes`` is larger)."""
    from cara.scenarios import generate

    _, ctx = _checked(src)
    grid = generate(ctx, strategy or src.strategy, "validation", None, int(seed))
    n = len(grid)
    idx = np.arange(n) if episodes >= n else np.unique(np.linspace(0, n - 1, episodes).round())
    return [grid[int(i)] for i in idx]
