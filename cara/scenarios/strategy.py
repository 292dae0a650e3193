"""Scenario strategies: named YAML files (``scenarios/*.yaml``) validated into frozen models.

A strategy says how many obstacles, how they are placed and move, whether a person is present
and how the validation grid is laid out. Units: metres, seconds, m/s; angles in **degrees** in
the file (converted to radians by the generator). Every key is optional; the defaults below are
cara's documented defaults (see ``docs/scenarios.md``). Unknown keys are errors.
"""

from __future__ import annotations

from pathlib import Path

from pydantic import BaseModel, ConfigDict, Field, model_validator

from cara.config import YamlDocument, read_yaml_document, require_mapping, validate_model
from cara.errors import ScenarioError
from cara.scenarios.dynamics import DynamicsParams

__all__ = [
    "Strategy",
    "load_strategy",
    "parse_strategy",
    "strategy_names",
    "STRATEGY_DIR",
    "STRATEGY_VERSION",
]

STRATEGY_VERSION = 1

#: Folder of the named strategies shipped with cara (repository root ``scenarios/``).
STRATEGY_DIR = Path(__file__).resolve().parents[2] / "scenarios"


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Range(_Model):
    """A closed interval ``[min, max]``."""

    min: float
    max: float

    @model_validator(mode="after")
    def _order(self):
        if self.max < self.min:
            raise ValueError(f"max ({self.max}) must be >= min ({self.min})")
        return self


class IntRange(Range):
    """A closed interval of counts ``[min, max]`` (integers >= 0)."""

    min: int = Field(ge=0)
    max: int = Field(ge=0)


class Vec3Range(_Model):
    min: tuple[float, float, float]
    max: tuple[float, float, float]

    @model_validator(mode="after")
    def _order(self):
        if any(a <= 0 for a in self.min) or any(
            b < a for a, b in zip(self.min, self.max, strict=True)
        ):
            raise ValueError("need 0 < min <= max on every axis")
        return self


class Band(_Model):
    """A distance band from the goal (metres) and the share of static obstacles drawn in it."""

    min: float = Field(default=0.0, ge=0)
    max: float | None = Field(default=None, gt=0)
    share: float = Field(ge=0, le=1)


class Bands(_Model):
    near: Band = Band(min=0.0, max=0.10, share=0.4)
    mid: Band = Band(min=0.10, max=0.25, share=0.4)
    far: Band = Band(min=0.25, max=None, share=0.2)

    @model_validator(mode="after")
    def _check(self):
        total = self.near.share + self.mid.share + self.far.share
        if abs(total - 1.0) > 1e-9:
            raise ValueError(f"the shares of near, mid and far must add up to 1, got {total:g}")
        for name in ("near", "mid"):
            b = getattr(self, name)
            if b.max is None or b.max <= b.min:
                raise ValueError(f"{name} needs max > min")
        if self.far.max is not None and self.far.max <= self.far.min:
            raise ValueError("far needs max > min (or no max: the whole workspace)")
        return self


class Dynamics(_Model):
    max_speed: float = Field(default=0.6, gt=0, le=0.6)
    min_speed: float = Field(default=0.1, ge=0)
    change_rate: float = Field(default=0.5, ge=0)
    toward_probability: float = Field(default=0.5, ge=0, le=1)
    direction_jitter_deg: float = Field(default=20.0, ge=0, le=90)

    @model_validator(mode="after")
    def _check(self):
        if self.min_speed > self.max_speed:
            raise ValueError("min_speed must be <= max_speed")
        return self


class Obstacles(_Model):
    count: IntRange = IntRange(min=0, max=3)
    dynamic_share: float = Field(default=0.5, ge=0, le=1)
    half_size: Vec3Range = Vec3Range(min=(0.02, 0.02, 0.02), max=(0.05, 0.05, 0.05))
    bands: Bands = Bands()
    dynamics: Dynamics = Dynamics()

    @model_validator(mode="after")
    def _check(self):
        if self.count.max > 3:
            raise ValueError(f"at most 3 obstacles per scenario, got count.max = {self.count.max}")
        return self


class Goal(_Model):
    clearance: float = Field(default=0.03, ge=0)


class Workspace(_Model):
    border: float = Field(default=0.20, gt=0)
    height: float = Field(default=0.50, gt=0)


class HumanKinds(_Model):
    reach_into_zone: float = Field(default=1.0, ge=0)
    lean_over_table: float = Field(default=1.0, ge=0)
    sudden_approach: float = Field(default=1.0, ge=0)


class Human(_Model):
    share: float = Field(default=0.0, ge=0, le=1)
    near_hazard_share: float = Field(default=0.5, ge=0, le=1)
    kinds: HumanKinds = HumanKinds()
    stature: Range | None = None
    walking_speed: Range = Range(min=0.5, max=1.4)
    approach_speed: float = Field(default=1.6, gt=0)
    lean_deg: float = Field(default=60.0, ge=0, le=90)
    waypoints: int = Field(default=4, ge=2, le=16)
    horizon: float = Field(default=10.0, gt=0)
    dt: float = Field(default=0.1, gt=0)

    @model_validator(mode="after")
    def _check(self):
        if self.stature is not None and (self.stature.min <= 0.5 or self.stature.max > 2.5):
            raise ValueError("stature must lie in (0.5, 2.5] m")
        if self.walking_speed.min <= 0:
            raise ValueError("walking_speed.min must be > 0")
        if self.horizon / self.dt > 10000:
            raise ValueError("horizon / dt must be at most 10000 samples")
        return self


class Validation(_Model):
    spacing: float = Field(default=0.05, gt=0)
    repeats: int = Field(default=10, ge=1)


class Strategy(_Model):
    """A validated strategy (see the module docstring for units)."""

    version: int = STRATEGY_VERSION
    name: str = "custom"
    description: str = ""
    goal: Goal = Goal()
    obstacles: Obstacles = Obstacles()
    workspace: Workspace = Workspace()
    human: Human = Human()
    validation: Validation = Validation()

    @model_validator(mode="after")
    def _version(self):
        if self.version != STRATEGY_VERSION:
            raise ValueError(f"unsupported strategy version {self.version}")
        return self

    def dynamics_params(self) -> DynamicsParams:
        d = self.obstacles.dynamics
        import math

        return DynamicsParams(
            max_speed=d.max_speed,
            min_speed=d.min_speed,
            change_rate=d.change_rate,
            toward_probability=d.toward_probability,
            direction_jitter=math.radians(d.direction_jitter_deg),
            border=self.workspace.border,
        )


def parse_strategy(
    data, file: str | Path | None = None, doc: YamlDocument | None = None
) -> Strategy:
    """Validate a strategy mapping (``doc``: the YAML document it came from, for line numbers);
    raises :class:`ScenarioError` naming key path, line, found, expected."""
    data = require_mapping(
        data,
        file,
        ScenarioError,
        expected="a YAML mapping of keys such as obstacles, human, validation",
        what="strategy",
        doc=doc,
        empty_ok=True,
    )
    return validate_model(data, Strategy, ScenarioError, file=file, doc=doc, what="strategy")


def strategy_names() -> tuple[str, ...]:
    """Names of the strategies shipped in ``scenarios/`` (file stems)."""
    if not STRATEGY_DIR.is_dir():
        return ()
    return tuple(sorted(p.stem for p in STRATEGY_DIR.glob("*.yaml")))


def load_strategy(name_or_path: str | Path) -> Strategy:
    """A named strategy (``default``, ``static3``, ...) or a YAML file path."""
    text_name = str(name_or_path)
    path = Path(text_name)
    if not (text_name.endswith((".yaml", ".yml")) or path.is_file()):
        names = strategy_names()
        if text_name not in names:
            raise ScenarioError(
                "unknown strategy",
                key_path="strategy",
                found=repr(text_name),
                expected=f"one of {list(names)} or a YAML file path",
            )
        path = STRATEGY_DIR / f"{text_name}.yaml"
    path, doc = read_yaml_document(path, ScenarioError, what="strategy file")
    return parse_strategy(doc.data, file=path, doc=doc)
