"""Anthropometric data (statures, landmark heights, reach figures, ISO 13854 gaps) and the
population an assessment uses.

The anthropometric numbers live in ``cara/data/standards/anthropometry.yaml`` with their source
and a ``verified`` flag; the ISO 13854 gaps, ISO 13857 Table 4 and upward reach are read from
``iso13854.yaml`` / ``iso13857.yaml`` through :func:`cara.risk.tables.load_standard` (one copy of
each table). This module derives the standing height band of each ISO/TS 15066 region
(:data:`cara.body.BODY_REGIONS`) for a population. Lengths in metres here (the tables' mm are
converted).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Any

import yaml

from cara.body import BODY_REGIONS
from cara.errors import ConfigError
from cara.io import load_yaml_data

__all__ = [
    "DATA_FILE",
    "Figure",
    "Person",
    "Population",
    "Anthropometry",
    "load_anthropometry",
    "population_from_statures",
]

DATA_FILE = Path(__file__).resolve().parent.parent / "data" / "standards" / "anthropometry.yaml"


@dataclass(frozen=True)
class Figure:
    """One number with its provenance. ``value`` in metres."""

    value: float
    source: str
    verified: bool


@dataclass(frozen=True)
class Person:
    """One member of the population: ``stature`` barefoot, metres."""

    id: str
    stature: float


@dataclass(frozen=True)
class Population:
    """The people an assessment considers.

    persons : tuple of :class:`Person` (at least one).
    allowance : metres added to every landmark for footwear / helmet (shoes 0.025 by default).
    """

    persons: tuple[Person, ...]
    allowance: float

    @property
    def tallest(self) -> float:
        """Stature of the tallest person, allowance included (metres)."""
        return max(p.stature for p in self.persons) + self.allowance

    @property
    def shortest(self) -> float:
        """Stature of the shortest person, barefoot (metres)."""
        return min(p.stature for p in self.persons)

    def as_dict(self) -> dict[str, Any]:
        return {
            "persons": [{"id": p.id, "stature_m": p.stature} for p in self.persons],
            "allowance_m": self.allowance,
            "tallest_m": self.tallest,
            "shortest_m": self.shortest,
        }


@dataclass(frozen=True)
class Anthropometry:
    """The loaded data file.

    landmarks : {name: fraction of stature}
    bands : {region id: (low landmark, high landmark, margin m)}
    reach : {name: Figure} -- ``upward_high_risk``, ``upper_limb_from_shoulder``, ...
    min_gaps : {region id: metres}, ISO 13854 gap of each ISO/TS 15066 region
    min_gap_parts : {region id: tuple of ISO 13854 part names it was taken from}
    default_population : Population
    """

    version: int
    landmarks: MappingProxyType
    landmarks_verified: bool
    bands: MappingProxyType
    reach: MappingProxyType
    min_gaps: MappingProxyType
    min_gap_parts: MappingProxyType
    min_gap_standard: str
    openings: tuple[tuple[float, float, float, float], ...]
    openings_standard: str
    statures: MappingProxyType
    allowances: MappingProxyType
    default_population: Population
    path: Path

    def height_bands(self, population: Population) -> dict[str, tuple[float, float]]:
        """Standing height band ``(low, high)`` in metres of every region, for ``population``.

        low = low landmark of the shortest person (barefoot) − margin; high = high landmark of
        the tallest person + allowance + margin. Bands overlap (standards.md §8 rule 1).
        """
        out = {}
        for region in BODY_REGIONS:
            lo_name, hi_name, margin = self.bands[region]
            lo = self.landmarks[lo_name] * population.shortest - margin
            hi = self.landmarks[hi_name] * max(p.stature for p in population.persons)
            out[region] = (max(0.0, lo), hi + population.allowance + margin)
        return out

    def standards(self) -> list[dict[str, Any]]:
        """Entries for the assessment's ``standards[]``: ``{id, edition, unverified_values}``
        of the standards and data this file draws on (unverified: figures marked [M])."""
        unverified_reach = sorted(k for k, f in self.reach.items() if not f.verified)
        return [
            {
                "id": "ISO 13857",
                "edition": self.openings_standard.split(":")[-1].split()[0],
                "unverified_values": [],
            },
            {
                "id": "ISO 13854",
                "edition": self.min_gap_standard.split(":")[-1],
                "unverified_values": [],
            },
            {
                "id": "ISO 13855",
                "edition": "2010",
                "unverified_values": [
                    f"Table 1 C_RO a={a} mm, b={b} mm" for a, b in _c_ro_unverified()
                ],
            },
            {
                "id": "cara anthropometry",
                "edition": str(self.version),
                "unverified_values": (
                    ["landmark fractions (height bands)"] if not self.landmarks_verified else []
                )
                + [f"reach.{k}" for k in unverified_reach],
            },
        ]

    def reach_through(self, size: float, shape: str) -> float | None:
        """ISO 13857 Table 4 safety distance s_r (m) for an opening of ``size`` e (m) and
        ``shape`` (slot | square | round); None when e exceeds the table (120 mm: the opening
        admits more than the arm, use the reach-over model)."""
        col = {"slot": 1, "square": 2, "round": 3}.get(shape)
        if col is None:
            raise ConfigError(
                "unknown opening shape",
                key_path="openings.shape",
                found=repr(shape),
                expected="slot | square | round",
            )
        for row in self.openings:
            if size <= row[0] + 1e-12:
                return row[col]
        return None

    def figure(self, name: str) -> Figure:
        _one_of(name, self.reach, "reach figure", file=self.path, key_path=f"reach.{name}")
        return self.reach[name]


def _kind_name(kind: type | tuple[type, ...]) -> str:
    kinds = kind if isinstance(kind, tuple) else (kind,)
    return " or ".join(k.__name__ for k in kinds)


def _get(doc: Any, path: str, file: Path, kind: type | tuple[type, ...]) -> Any:
    node = doc
    for key in path.split("."):
        if not isinstance(node, dict) or key not in node:
            raise ConfigError(
                "missing key",
                file=file,
                key_path=path,
                found="nothing",
                expected=_kind_name(kind),
            )
        node = node[key]
    kinds = kind if isinstance(kind, tuple) else (kind,)
    if not isinstance(node, kind) or (isinstance(node, bool) and bool not in kinds):
        raise ConfigError(
            "wrong type", file=file, key_path=path, found=repr(node), expected=_kind_name(kind)
        )
    return node


def _one_of(
    value: Any,
    choices: Any,
    what: str,
    *,
    file: str | Path | None,
    key_path: str,
    expected: str | None = None,
) -> Any:
    """``value`` when it is one of ``choices`` (a mapping or collection of names); else
    ConfigError "unknown <what>" naming ``file``, ``key_path``, the value found and
    ``expected`` (default: the sorted choices)."""
    if value not in choices:
        raise ConfigError(
            f"unknown {what}",
            file=file,
            key_path=key_path,
            found=repr(value),
            expected=expected or "one of " + ", ".join(sorted(choices)),
        )
    return value


def _in_range(
    value: Any,
    bounds: tuple[float, float],
    what: str,
    expected: str,
    *,
    file: str | Path | None,
    key_path: str,
) -> float:
    """``value`` as a float when it is a number (not a bool) with ``lo <= value <= hi``
    (``bounds``, in the value's unit); else ConfigError "<what> out of range" naming ``file``,
    ``key_path``, the value found and ``expected``."""
    lo, hi = bounds
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not lo <= value <= hi:
        raise ConfigError(
            f"{what} out of range",
            file=file,
            key_path=key_path,
            found=repr(value),
            expected=expected,
        )
    return float(value)


def _length(doc: Any, path: str, file: Path) -> float:
    v = float(_get(doc, path, file, (int, float)))
    if not 0.0 <= v < 5.0:
        raise ConfigError(
            "length out of range",
            file=file,
            key_path=path,
            found=f"{v} m",
            expected="0 <= length < 5 m",
        )
    return v


def _c_ro_unverified() -> tuple:
    from cara.risk.tables import load_standard

    return tuple(tuple(c) for c in load_standard("iso13855")["c_ro"].get("unverified_cells", ()))


def _iso_tables():
    """ISO 13854 gaps by region, ISO 13857 Table 4 and upward reach, from cara.risk's tables."""
    from cara.risk.tables import load_standard

    t54 = load_standard("iso13854")
    parts = {k: float(v["value"]) / 1000.0 for k, v in t54["gaps_mm"].items()}
    gaps = {r: max(parts[p] for p in t54["region_parts"][r]) for r in BODY_REGIONS}
    gap_parts = {r: tuple(t54["region_parts"][r]) for r in BODY_REGIONS}
    t57 = load_standard("iso13857")
    rows = tuple(
        tuple(float(row[k]) / 1000.0 for k in ("max_e", "slot", "square", "round"))
        for row in t57["table4"]["rows"]
    )
    up = t57["upward_reach_mm"]
    upward = {
        f"upward_{k}": Figure(
            float(up[k]["value"]) / 1000.0,
            f"{t57.id}:{t57.edition} 4.2, reaching upward, {k.replace('_', ' ')}",
            up[k]["mark"] != "M",
        )
        for k in ("high_risk", "low_risk")
    }
    return (
        gaps,
        gap_parts,
        f"{t54.id}:{t54.edition}",
        rows,
        f"{t57.id}:{t57.edition} Table 4",
        upward,
    )


_LOADED: dict[tuple, Anthropometry] = {}


def load_anthropometry(path: str | Path | None = None) -> Anthropometry:
    """Load the anthropometry data file (default: the one shipped with cara).

    The result (frozen) is reused while the file's resolved path, size and modification time
    are unchanged, so the several users of one assessment read it once.
    Raises :class:`cara.errors.ConfigError` naming the file and key path on bad content.
    """
    file = Path(path) if path is not None else DATA_FILE
    try:
        st = file.stat()
        key = (str(file.resolve()), st.st_size, st.st_mtime_ns)
    except OSError:
        key = None
    if key is not None and key in _LOADED:
        return _LOADED[key]
    out = _read_anthropometry(file)
    if key is not None:
        _LOADED[key] = out
    return out


def _read_anthropometry(file: Path) -> Anthropometry:
    try:
        doc = load_yaml_data(file.read_text(encoding="utf-8"))
    except (OSError, yaml.YAMLError) as exc:
        raise ConfigError("cannot read anthropometry data", file=file, found=str(exc)) from None
    if not isinstance(doc, dict) or doc.get("schema") != "cara.anthropometry/1":
        raise ConfigError(
            "not an anthropometry file",
            file=file,
            key_path="schema",
            found=repr(doc.get("schema") if isinstance(doc, dict) else doc),
            expected="'cara.anthropometry/1'",
        )
    fr = _get(doc, "landmarks.fractions", file, dict)
    landmarks = {}
    for k in fr:
        path = f"landmarks.fractions.{k}"
        landmarks[k] = _in_range(
            _get(doc, path, file, (int, float)),
            (0.0, 1.0),
            "landmark fraction",
            "0 <= fraction <= 1",
            file=file,
            key_path=path,
        )
    bands = {}
    regions = _get(doc, "height_bands.regions", file, dict)
    for region in BODY_REGIONS:
        entry = _get(doc, f"height_bands.regions.{region}", file, dict)
        for side in ("low", "high"):
            _one_of(
                entry.get(side),
                landmarks,
                "landmark",
                file=file,
                key_path=f"height_bands.regions.{region}.{side}",
            )
        margin = float(entry.get("margin", 0.0))
        bands[region] = (entry["low"], entry["high"], margin)
    extra = set(regions) - set(BODY_REGIONS)
    if extra:
        raise ConfigError(
            "unknown body region",
            file=file,
            key_path="height_bands.regions",
            found=", ".join(sorted(extra)),
            expected="ids of cara.body.BODY_REGIONS",
        )
    reach = {}
    for name in _get(doc, "reach", file, dict):
        reach[name] = Figure(
            _length(doc, f"reach.{name}.value", file),
            str(_get(doc, f"reach.{name}.source", file, str)),
            bool(_get(doc, f"reach.{name}.verified", file, bool)),
        )
    gaps, gap_parts, gap_standard, openings, openings_standard, upward = _iso_tables()
    reach.update(upward)
    statures = {}
    for table, sexes in _get(doc, "statures", file, dict).items():
        if table in ("source", "verified"):
            continue
        for sex, pcts in sexes.items():
            for pct in pcts:
                statures[(table, sex, pct)] = _length(doc, f"statures.{table}.{sex}.{pct}", file)
    allowances = {k: _length(doc, f"allowances.{k}", file) for k in ("shoes", "helmet")}
    persons = []
    for i, p in enumerate(_get(doc, "default_population.persons", file, list)):
        key = _one_of(
            (p.get("table"), p.get("sex"), p.get("percentile")),
            statures,
            "stature",
            file=file,
            key_path=f"default_population.persons[{i}]",
            expected="a (table, sex, percentile) present under statures",
        )
        persons.append(Person(str(p["id"]), statures[key]))
    allowance = (allowances["shoes"] if doc["default_population"].get("shoes", True) else 0.0) + (
        allowances["helmet"] if doc["default_population"].get("helmet", False) else 0.0
    )
    return Anthropometry(
        version=int(_get(doc, "version", file, int)),
        landmarks=MappingProxyType(landmarks),
        landmarks_verified=bool(_get(doc, "landmarks.verified", file, bool)),
        bands=MappingProxyType(bands),
        reach=MappingProxyType(reach),
        min_gaps=MappingProxyType(gaps),
        min_gap_parts=MappingProxyType(gap_parts),
        min_gap_standard=gap_standard,
        openings=openings,
        openings_standard=openings_standard,
        statures=MappingProxyType(statures),
        allowances=MappingProxyType(allowances),
        default_population=Population(tuple(persons), allowance),
        path=file,
    )


def population_from_statures(
    statures: dict[str, float],
    allowance: float = 0.025,
    *,
    file: str | Path | None = None,
    key_path: str = "population",
) -> Population:
    """A population from ``{person id: barefoot stature (m)}``; statures must be 0.5-2.5 m."""
    if not statures:
        raise ConfigError(
            "empty population",
            file=file,
            key_path=key_path,
            found="no persons",
            expected="at least one person with a stature in metres",
        )
    persons = []
    for pid, h in statures.items():
        stature = _in_range(
            h,
            (0.5, 2.5),
            "stature",
            "a stature in metres between 0.5 and 2.5",
            file=file,
            key_path=f"{key_path}.{pid}",
        )
        persons.append(Person(str(pid), stature))
    allowance = _in_range(
        allowance, (0.0, 0.2), "allowance", "0 to 0.2 m", file=file, key_path=f"{key_path}.allowance"
    )
    return Population(tuple(persons), allowance)
