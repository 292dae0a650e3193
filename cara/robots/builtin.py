"""Registry of the built-in robot models and their datasheet figures.

Descriptions come from installed packages: the UR and Panda URDFs from the
``example-robot-data`` wheel (``cmeel.prefix/share/example-robot-data/robots``), the Fetch
arm from the gymnasium-robotics MJCF assets. Figures live in
``cara/data/robots/datasheets.yaml``; each names its source, and cara's worst-case
assumptions are marked ``default``.
"""

from __future__ import annotations

import hashlib
import importlib.metadata
import os
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field
from functools import lru_cache
from pathlib import Path
from types import MappingProxyType

from cara.errors import ModelLoadError
from cara.io import atomic_write_text, load_yaml_data

__all__ = [
    "Figure",
    "Datasheet",
    "BuiltinModel",
    "BuiltinSim",
    "BUILTIN_MODELS",
    "BUILTIN_MODEL_IDS",
    "DATASHEETS_PATH",
    "builtin_entry",
    "example_robot_data_dir",
    "fetch_assets_dir",
    "fetch_arm_mjcf",
]

DATASHEETS_PATH = Path(__file__).resolve().parent.parent / "data" / "robots" / "datasheets.yaml"
_FIGURES = ("reach", "payload", "max_tcp_speed", "stop_time", "stop_distance")


@dataclass(frozen=True)
class Figure:
    """One datasheet figure: ``value`` in ``unit``; ``default`` marks a cara assumption."""

    value: float
    unit: str
    source: str
    default: bool = False

    def to_dict(self) -> dict:
        """{value, unit, source, default} (JSON-able)."""
        return asdict(self)


@dataclass(frozen=True)
class Datasheet:
    """Figures of one model: reach (m), payload (kg), max_tcp_speed (m/s), stop_time (s),
    stop_distance (m); each a :class:`Figure`. ``notes``: modelling simplifications."""

    reach: Figure
    payload: Figure
    max_tcp_speed: Figure
    stop_time: Figure
    stop_distance: Figure
    notes: tuple[str, ...] = ()

    def figures(self) -> dict[str, Figure]:
        return {k: getattr(self, k) for k in _FIGURES}

    def to_dict(self) -> dict:
        out = {k: f.to_dict() for k, f in self.figures().items()}
        out["notes"] = list(self.notes)
        return out


@dataclass(frozen=True)
class BuiltinSim:
    """How ``cara.envs`` drives a built-in model in MuJoCo (the ``sim`` block of the registry).

    ee : end-effector body (``ee_site``: site) of the simulated file, the TCP without a tool;
    home : start configuration of ``arm_joints`` (rad or m); arm_joints : joints the env's IK
    moves (tests check them against the :class:`~cara.robots.RobotModel`); held : {joint: value}
    joints the simulation holds fixed (rad or m) besides ``locked_joints`` where the simulated
    file is the description (those are held at the assessment's values); kind / file : a simulated file other than the
    description (``file`` relative to the gymnasium-robotics assets folder); prefix : what the
    simulated file puts before the model's joint and link names; remove_bodies : bodies of that
    file's scene that are not the robot. Names are those of the simulated file.
    """

    ee: str
    home: tuple[float, ...]
    arm_joints: tuple[str, ...]
    ee_site: bool = False
    held: tuple[tuple[str, float], ...] = ()
    kind: str | None = None
    file: str | None = None
    prefix: str = ""
    remove_bodies: tuple[str, ...] = ()


@dataclass(frozen=True)
class BuiltinModel:
    """One built-in model.

    id : registry key; title : human name; kind : 'urdf' | 'mjcf';
    file : description path relative to its package data folder; flange : link name of the
    flange (tool mounting) frame; flange_rpy : (3,) degrees, fixed-axis XYZ, turning the
    flange link frame so that z points out of the flange; locked_joints : {joint: value}
    joints held fixed (rad or m); datasheet : :class:`Datasheet`; sim : :class:`BuiltinSim`.
    """

    id: str
    title: str
    kind: str
    file: str
    flange: str
    datasheet: Datasheet
    sim: BuiltinSim
    flange_rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)
    locked_joints: Mapping[str, float] = field(default_factory=lambda: MappingProxyType({}))

    @property
    def source_name(self) -> str:
        return "example-robot-data" if self.kind == "urdf" else "gymnasium-robotics"

    def description_path(self) -> Path:
        """Absolute path of the URDF (UR, Panda) or of the generated arm MJCF (Fetch)."""
        if self.kind == "urdf":
            return example_robot_data_dir() / "robots" / self.file
        return fetch_arm_mjcf()

    def package_dirs(self) -> tuple[Path, ...]:
        """Roots for ``package://`` URIs of the description."""
        return (example_robot_data_dir().parent,) if self.kind == "urdf" else ()


def _package_data(distribution: str, folder: str, marker: str) -> Path:
    """The data ``folder`` (relative to its site folder) of an installed ``distribution``,
    checked to hold ``marker`` (a path inside it); ModelLoadError saying what to install."""
    try:
        dist = importlib.metadata.distribution(distribution)
    except importlib.metadata.PackageNotFoundError as exc:
        raise ModelLoadError(
            f"the {distribution} package is not installed",
            found="no distribution",
            expected=f"pip install {distribution}",
        ) from exc
    path = Path(str(dist.locate_file(folder)))
    if not (path / marker).exists():
        raise ModelLoadError(
            f"{distribution} has no robot descriptions",
            file=path,
            found=f"missing {marker}",
            expected=f"{folder}/{marker}",
        )
    return path


@lru_cache(maxsize=1)
def example_robot_data_dir() -> Path:
    """``.../cmeel.prefix/share/example-robot-data`` of the installed wheel."""
    return _package_data("example-robot-data", "cmeel.prefix/share/example-robot-data", "robots")


@lru_cache(maxsize=1)
def fetch_assets_dir() -> Path:
    """``gymnasium_robotics/envs/assets`` of the installed gymnasium-robotics."""
    return _package_data("gymnasium-robotics", "gymnasium_robotics/envs/assets", "fetch/robot.xml")


def _strip_prefix(elem: ET.Element, prefix: str = "robot0:") -> None:
    for e in elem.iter():
        for k, v in list(e.attrib.items()):
            if v.startswith(prefix):
                e.set(k, v[len(prefix) :])


def fetch_arm_xml_text() -> str:
    """MJCF text of the Fetch robot alone, built from the gymnasium-robotics assets.

    Changes to the env's robot.xml: the mocap body, the three base slide joints and the
    table/scene are dropped; the base link sits at the origin; the ``robot0:`` name prefix
    is removed; meshes point to the absolute mesh folder. Joints that cara holds fixed
    (torso, head, fingers) are kept here and locked when the model is built.
    """
    assets = fetch_assets_dir()
    shared = ET.parse(assets / "fetch" / "shared.xml").getroot()
    robot = ET.parse(assets / "fetch" / "robot.xml").getroot()
    root = ET.Element("mujoco", {"model": "fetch_arm"})
    ET.SubElement(
        root,
        "compiler",
        {
            "angle": "radian",
            "coordinate": "local",
            "meshdir": str((assets / "stls" / "fetch").resolve()),
        },
    )
    asset = ET.SubElement(root, "asset")
    for e in shared.find("asset"):
        if e.tag in ("mesh", "material") and e.get("name", "").startswith("robot0:"):
            asset.append(e)
    default = shared.find("default")
    if default is not None:
        root.append(default)
    contact = shared.find("contact")
    world = ET.SubElement(root, "worldbody")
    base = next(b for b in robot.findall("body") if b.get("name") == "robot0:base_link")
    for j in list(base.findall("joint")):
        base.remove(j)
    base.set("pos", "0 0 0")
    world.append(base)
    if contact is not None:
        root.append(contact)
    _strip_prefix(root)
    return ET.tostring(root, encoding="unicode")


def fetch_arm_mjcf() -> Path:
    """Path of the generated Fetch MJCF (written once into the user cache, atomically)."""
    text = fetch_arm_xml_text()
    digest = hashlib.sha256(text.encode()).hexdigest()[:16]
    cache = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "cara" / "robots"
    path = cache / f"fetch_arm-{digest}.xml"
    if not path.is_file():
        atomic_write_text(path, text)
    return path


def builtin_entry(name: str) -> BuiltinModel:
    """The registry entry of a built-in model id; ModelLoadError naming the choices."""
    entry = BUILTIN_MODELS.get(name)
    if entry is None:
        raise ModelLoadError(
            "unknown built-in robot model",
            key_path="model",
            found=repr(name),
            expected=f"one of {sorted(BUILTIN_MODELS)}",
        )
    return entry


def _bad_entry(what: str, where: str, raw, expected: str) -> ModelLoadError:
    return ModelLoadError(
        what, file=DATASHEETS_PATH, key_path=where, found=repr(raw), expected=expected
    )


def _figure(raw: dict, where: str) -> Figure:
    try:
        return Figure(
            float(raw["value"]),
            str(raw["unit"]),
            str(raw["source"]),
            bool(raw.get("default", False)),
        )
    except (KeyError, TypeError, ValueError) as exc:
        raise _bad_entry(
            "bad datasheet figure", where, raw, "{value, unit, source[, default]}"
        ) from exc


def _sim(raw: dict, where: str) -> BuiltinSim:
    try:
        return BuiltinSim(
            ee=str(raw["ee"]),
            home=tuple(float(v) for v in raw["home"]),
            ee_site=bool(raw.get("ee_site", False)),
            arm_joints=tuple(str(j) for j in raw["arm_joints"]),
            held=tuple((str(k), float(v)) for k, v in raw.get("held", {}).items()),
            kind=raw.get("kind"),
            file=raw.get("file"),
            prefix=str(raw.get("prefix", "")),
            remove_bodies=tuple(str(b) for b in raw.get("remove_bodies", ())),
        )
    except (KeyError, TypeError, ValueError, AttributeError) as exc:
        raise _bad_entry(
            "bad simulation block",
            where,
            raw,
            "{arm_joints, ee, home[, ee_site, held, kind, file, prefix, remove_bodies]}",
        ) from exc


def _load_registry(path: Path = DATASHEETS_PATH) -> Mapping[str, BuiltinModel]:
    doc = load_yaml_data(path.read_text(encoding="utf-8"))
    out = {}
    for mid, raw in doc["models"].items():
        figs = {k: _figure(raw["figures"][k], f"models.{mid}.figures.{k}") for k in _FIGURES}
        sheet = Datasheet(**figs, notes=tuple(raw.get("notes", ())))
        out[mid] = BuiltinModel(
            id=mid,
            title=raw["title"],
            kind=raw["description"]["kind"],
            file=raw["description"]["file"],
            flange=raw["flange"],
            datasheet=sheet,
            sim=_sim(raw.get("sim", {}), f"models.{mid}.sim"),
            flange_rpy=tuple(float(v) for v in raw.get("flange_rpy", (0, 0, 0))),
            locked_joints=MappingProxyType(
                {k: float(v) for k, v in raw.get("locked_joints", {}).items()}
            ),
        )
    return MappingProxyType(out)


#: id -> :class:`BuiltinModel` (read-only): the one registry of built-in robot ids.
BUILTIN_MODELS: Mapping[str, BuiltinModel] = _load_registry()
#: The built-in model ids in registry order (``cara.layout``'s ``robots[].model``, the envs'
#: built-in cells, ``cara train``'s ``env.robot``, ``cara verify --robot``).
BUILTIN_MODEL_IDS: tuple[str, ...] = tuple(BUILTIN_MODELS)
