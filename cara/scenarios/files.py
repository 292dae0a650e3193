"""Scenario files: ``cara.scenarios/1``, an NPZ of plain arrays plus a JSON header.

The file is a zip (numpy's NPZ layout) holding one ``.npy`` per field of
:class:`~cara.scenarios.types.ScenarioBatch` and ``meta.npy``: the UTF-8 bytes (uint8) of a JSON
object with ``format`` (``"cara.scenarios/1"``), ``layout_sha256``, ``robot``, ``task``,
``strategy`` (name and full validated content), ``seed``, ``split``, ``count``, ``zone_ids``,
``dynamics``, the code tables (``human_kinds``, ``obstacle_bands``, ``capsule_regions``),
``warnings``, ``approximations``, ``winnability`` (``checked``, ``method``, ``redraws`` =
``goal_redraws`` + ``obstacle_redraws``, ``dropped_goals``, ``unresolved``), ``redraws`` (the
same total) and ``cara_version``. No object arrays: it loads with
``allow_pickle=False``. Bytes are deterministic (fixed zip timestamps, sorted order), so the
same inputs and seed give the same file; it is written atomically.
"""

from __future__ import annotations

import dataclasses
import io
import json
import zipfile
from pathlib import Path

import numpy as np

from cara.errors import ScenarioError
from cara.io import atomic_write_bytes, read_npz
from cara.scenarios.dynamics import DynamicsParams
from cara.scenarios.generate import ScenarioSet, WinnabilityRecord
from cara.scenarios.human import CAPSULE_REGIONS
from cara.scenarios.strategy import parse_strategy
from cara.scenarios.types import HUMAN_KINDS, OBSTACLE_BANDS, ScenarioBatch

__all__ = ["FORMAT", "save_scenarios", "load_scenarios", "scenarios_to_bytes"]

FORMAT = "cara.scenarios/1"
_EPOCH = (1980, 1, 1, 0, 0, 0)


def _meta(s: ScenarioSet) -> dict:
    from cara import __version__

    b = s.batch
    return {
        "format": FORMAT,
        "cara_version": __version__,
        "layout_sha256": s.layout_sha256,
        "robot": s.robot_id,
        "task": s.task_id,
        "strategy": {"name": s.strategy.name, "content": s.strategy.model_dump(mode="json")},
        "seed": s.seed,
        "split": s.split,
        "count": len(b),
        "zone_ids": list(b.zone_ids),
        "dynamics": dataclasses.asdict(b.dynamics),
        "human_kinds": list(HUMAN_KINDS),
        "obstacle_bands": list(OBSTACLE_BANDS),
        "capsule_regions": list(CAPSULE_REGIONS),
        "units": "cell frame, metres, m/s, seconds, radians",
        "warnings": list(s.warnings),
        "approximations": list(s.approximations),
        "winnability": s.winnability.as_dict(),
        "redraws": s.winnability.redraws,
    }


def scenarios_to_bytes(s: ScenarioSet) -> bytes:
    """The file's bytes (deterministic)."""
    arrays = {name: np.asarray(getattr(s.batch, name)) for name in ScenarioBatch.ARRAY_FIELDS}
    meta = json.dumps(_meta(s), sort_keys=True, allow_nan=False).encode("utf-8")
    arrays["meta"] = np.frombuffer(meta, dtype=np.uint8)
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", compression=zipfile.ZIP_DEFLATED) as zf:
        for name in sorted(arrays):
            arr = np.ascontiguousarray(arrays[name])
            if arr.dtype == object:
                raise TypeError(f"array {name!r} has dtype object; cara never writes pickles")
            npy = io.BytesIO()
            np.lib.format.write_array(npy, arr, allow_pickle=False)
            info = zipfile.ZipInfo(f"{name}.npy", date_time=_EPOCH)
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = 0o644 << 16
            zf.writestr(info, npy.getvalue())
    return buf.getvalue()


def save_scenarios(s: ScenarioSet, path: str | Path) -> Path:
    """Write ``s`` to ``path`` (atomically); returns the path."""
    path = Path(path)
    atomic_write_bytes(path, scenarios_to_bytes(s))
    return path


def load_scenarios(path: str | Path) -> ScenarioSet:
    """Read a ``cara.scenarios/1`` file back into the same typed :class:`ScenarioSet`."""
    path = Path(path)
    if not path.is_file():
        raise ScenarioError("scenario file not found", file=path, found="no such file")
    data = read_npz(
        path,
        ScenarioError,
        what="scenario file",
        expected=f"an NPZ file written by cara ({FORMAT})",
        required=("meta",),
    )
    try:
        meta = json.loads(data.pop("meta").tobytes().decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ScenarioError("bad header", file=path, key_path="meta", found=str(exc)) from None
    if meta.get("format") != FORMAT:
        raise ScenarioError(
            "unsupported scenario format",
            file=path,
            key_path="meta.format",
            found=repr(meta.get("format")),
            expected=repr(FORMAT),
        )
    missing = [k for k in ScenarioBatch.ARRAY_FIELDS if k not in data]
    if missing:
        raise ScenarioError(
            "missing arrays", file=path, found=str(missing), expected="every ScenarioBatch field"
        )
    batch = ScenarioBatch(
        **{k: data[k] for k in ScenarioBatch.ARRAY_FIELDS},
        zone_ids=tuple(meta["zone_ids"]),
        dynamics=DynamicsParams(**meta["dynamics"]),
        seed=int(meta["seed"]),
        split=str(meta["split"]),
    )
    strategy = parse_strategy(meta["strategy"]["content"], file=path)
    return ScenarioSet(
        batch=batch,
        strategy=strategy,
        split=str(meta["split"]),
        seed=int(meta["seed"]),
        robot_id=str(meta["robot"]),
        task_id=str(meta["task"]),
        layout_sha256=str(meta["layout_sha256"]),
        warnings=tuple(meta["warnings"]),
        approximations=tuple(meta["approximations"]),
        winnability=_winnability(meta.get("winnability")),
    )


def _winnability(record) -> WinnabilityRecord:
    """The header's ``winnability`` (absent in files written before it: not checked)."""
    if not isinstance(record, dict):
        return WinnabilityRecord(checked=False)
    keys = ("goal_redraws", "obstacle_redraws", "dropped_goals", "unresolved")
    return WinnabilityRecord(
        checked=bool(record.get("checked", False)),
        method=str(record.get("method", "")),
        **{k: int(record.get(k, 0)) for k in keys},
    )
