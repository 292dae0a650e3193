"""Hyper-parameter sweeps on Ray Tune (``cara sweep SWEEP.yaml``).

A sweep file names a base training config and the trials as the product of ``variants``
(named override mappings, e.g. one per agent) and ``grid`` (dotted key -> list of values)::

    cara_sweep: 1
    name: punish_weight
    base: ur5_static3_her_ddpg.yaml          # relative to the sweep file
    variants:
      her: {agent: {algo: her_ddpg}, env: {reward: {mode: sparse}}}
      hra2: {agent: {algo: hra}, env: {reward: {mode: hra2}}}
    grid:
      env.reward.alpha_collision: [0.5, 1, 2, 5, 10, 20]
    overrides: {total_steps: 300000}         # applied to every trial (optional)
    num_cpus: 2                              # local Ray cluster size (ignored with --address)
    cpus_per_trial: 1
    metric: best_val_safe_success            # column the plot shows

Every trial's config is validated before Ray starts (a bad value fails the sweep at once with
the trial's name in the key path). Each trial runs :func:`cara.training.train` into
``<out>/trials/<trial>/``; the results land in ``<out>/results.csv`` and ``<out>/results.png``.
"""

from __future__ import annotations

import csv
import io
import itertools
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field

from cara.config import validate_model
from cara.errors import ConfigError
from cara.io import atomic_write_figure, atomic_write_text
from cara.training.config import TrainConfig, _merge, parse_config, read_mapping

__all__ = ["SweepConfig", "SweepTrial", "load_sweep", "expand_trials", "run_sweep"]

_METRICS = ("best_val_safe_success", "final_val_safe_success", "steps_per_s")


class SweepConfig(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    cara_sweep: Literal[1] = 1
    name: str
    base: str
    variants: dict[str, dict[str, Any]] = {"default": {}}
    grid: dict[str, list[Any]] = {}
    overrides: dict[str, Any] = {}
    num_cpus: int = Field(2, ge=1)
    cpus_per_trial: float = Field(1, gt=0)
    metric: Literal["best_val_safe_success", "final_val_safe_success", "steps_per_s"] = (
        "best_val_safe_success"
    )


@dataclass(frozen=True)
class SweepTrial:
    """One trial: its name, the grid values (dotted key -> value) and the full config."""

    name: str
    variant: str
    params: dict
    config: TrainConfig


def load_sweep(path: str | Path) -> tuple[SweepConfig, dict]:
    """Read a sweep file; returns it and the base training config mapping it names."""
    path, doc, data = read_mapping(path, "sweep file")
    sweep = validate_model(data, SweepConfig, ConfigError, file=path, doc=doc, what="sweep file")
    base_path = Path(sweep.base)
    if not base_path.is_absolute():
        base_path = path.parent / base_path
    _, _, base = read_mapping(base_path, "base training config")
    return sweep, base


def _dotted(key: str, value: Any) -> dict:
    out: Any = value
    for part in reversed(key.split(".")):
        out = {part: out}
    return out


def _slug(value: Any) -> str:
    return str(value).replace(" ", "").replace("/", "_")


def expand_trials(
    sweep: SweepConfig, base: dict, file: str | Path | None = None
) -> list[SweepTrial]:
    """All trials (variants x grid), each validated; names ``<variant>-<key>=<value>...``."""
    keys = list(sweep.grid)
    trials = []
    for variant, vover in sweep.variants.items():
        for values in itertools.product(*(sweep.grid[k] for k in keys)):
            params = dict(zip(keys, values, strict=True))
            name = "-".join(
                [variant] + [f"{k.split('.')[-1]}={_slug(v)}" for k, v in params.items()]
            )
            data = _merge(_merge(base, sweep.overrides), vover if isinstance(vover, dict) else {})
            for k, v in params.items():
                data = _merge(data, _dotted(k, v))
            data = _merge(data, {"name": f"{sweep.name}-{name}"})
            try:
                cfg = parse_config(data, file)
            except ConfigError as exc:
                raise ConfigError(
                    f"trial {name!r} is not a valid training config: {exc}",
                    file=file,
                    key_path=f"variants.{variant}",
                ) from None
            trials.append(SweepTrial(name, variant, params, cfg))
    if not trials:
        raise ConfigError(
            "the sweep has no trials", file=file, key_path="grid", expected="non-empty lists"
        )
    return trials


def _trainable(config: dict) -> None:
    """Ray Tune function trainable: trains one trial (``config["spec"]``), reports its summary."""
    from ray import tune

    from cara.training.run import train

    spec = config["spec"]
    cfg = TrainConfig.model_validate(spec["config"])
    summary = train(cfg, output=spec["output"], resume=True)
    metrics = {
        "steps": summary.steps,
        "steps_per_s": summary.steps_per_s,
        "final_val_safe_success": summary.final_val_safe_success,
        "best_val_safe_success": summary.best_val_safe_success,
        "status": summary.status,
    }
    tune.report({k: (-1.0 if v is None else v) for k, v in metrics.items()})


def run_sweep(
    path: str | Path, *, output: str | Path | None = None, address: str | None = None
) -> list[dict]:
    """Run every trial of the sweep file on Ray Tune; write results.csv and results.png.

    address : None starts a local Ray instance with ``num_cpus`` CPUs (no cluster needed);
        otherwise ``ray.init(address=address)`` joins an existing cluster (e.g. ``auto`` or
        ``ray://host:10001``), and trial outputs must then be on storage every node sees.
    Returns one row per trial (name, variant, grid values, steps, rates, steps/s).
    """
    import ray
    from ray import tune

    path = Path(path)
    sweep, base = load_sweep(path)
    trials = expand_trials(sweep, base, path)
    out = (Path(output) if output is not None else Path("runs") / sweep.name).resolve()
    out.mkdir(parents=True, exist_ok=True)
    started = False
    if not ray.is_initialized():
        if address is None:
            ray.init(num_cpus=sweep.num_cpus, include_dashboard=False, log_to_driver=False)
        else:
            ray.init(address=address, include_dashboard=False, log_to_driver=False)
        started = True
    try:
        specs = [
            {
                "name": t.name,
                "config": t.config.model_dump(),
                "output": str(out / "trials" / t.name),
            }
            for t in trials
        ]
        tuner = tune.Tuner(
            tune.with_resources(_trainable, {"cpu": sweep.cpus_per_trial}),
            param_space={"spec": tune.grid_search(specs)},
            run_config=tune.RunConfig(name=sweep.name, storage_path=str(out / "ray"), verbose=0),
        )
        grid = tuner.fit()
    finally:
        if started:
            ray.shutdown()
    by_name = {}
    for res in grid:
        if res.error is not None:
            raise RuntimeError(f"sweep trial failed: {res.error}")
        by_name[res.config["spec"]["name"]] = res.metrics
    rows = []
    for t in trials:
        m = by_name.get(t.name, {})
        row = {"trial": t.name, "variant": t.variant, **t.params}
        for k in ("steps", *_METRICS):
            v = m.get(k)
            row[k] = None if v is None or v == -1.0 else v
        rows.append(row)
    _write_table(out, rows)
    _plot(out, rows, sweep)
    return rows


def _write_table(out: Path, rows: list[dict]) -> None:
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(rows[0]))
    w.writeheader()
    w.writerows(rows)
    atomic_write_text(out / "results.csv", buf.getvalue())


def format_table(rows: list[dict]) -> str:
    """The results as an aligned text table."""
    cols = list(rows[0])
    cells = [[_fmt(r[c]) for c in cols] for r in rows]
    widths = [max(len(c), *(len(x[i]) for x in cells)) for i, c in enumerate(cols)]
    lines = ["  ".join(c.ljust(w) for c, w in zip(cols, widths, strict=True))]
    lines += ["  ".join(x.ljust(w) for x, w in zip(r, widths, strict=True)) for r in cells]
    return "\n".join(lines)


def _fmt(v: Any) -> str:
    if v is None:
        return "-"
    if isinstance(v, float):
        return f"{v:.3f}"
    return str(v)


def _plot(out: Path, rows: list[dict], sweep: SweepConfig) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    keys = list(sweep.grid)
    fig, ax = plt.subplots(figsize=(6, 3.5))
    for variant in sweep.variants:
        vr = [r for r in rows if r["variant"] == variant]
        ys = [r[sweep.metric] if r[sweep.metric] is not None else float("nan") for r in vr]
        if len(keys) == 1 and all(isinstance(r[keys[0]], (int, float)) for r in vr):
            ax.plot([r[keys[0]] for r in vr], ys, marker="o", label=variant)
            ax.set_xlabel(keys[0])
            if all(r[keys[0]] > 0 for r in vr):
                ax.set_xscale("log")
        else:
            ax.plot(range(len(vr)), ys, marker="o", label=variant)
            ax.set_xlabel("trial")
    ax.set_ylabel(sweep.metric)
    ax.set_title(sweep.name)
    ax.legend(loc="best")
    fig.tight_layout()
    atomic_write_figure(out / "results.png", fig)
