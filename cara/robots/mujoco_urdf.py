"""URDF text that MuJoCo's URDF importer accepts (for simulation in cara.envs and for tests).

MuJoCo does not resolve ``package://`` URIs, cannot read COLLADA visual meshes, and fuses
fixed links by default. :func:`urdf_for_mujoco` removes ``<visual>`` elements, rewrites mesh
URIs to absolute paths and adds ``<mujoco><compiler fusestatic="false"/></mujoco>`` so every
URDF link becomes a MuJoCo body of the same name. Pure XML: imports no engine.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

from cara.errors import ModelLoadError

__all__ = ["urdf_for_mujoco", "resolve_package_uri"]


def resolve_package_uri(uri: str, package_dirs, base_dir: Path) -> Path:
    """Absolute path of a URDF mesh ``filename``.

    ``package://pkg/rest`` is looked up as ``<dir>/pkg/rest`` for each of ``package_dirs``;
    ``file://`` and plain paths resolve against ``base_dir`` (the URDF's folder).
    """
    if uri.startswith("package://"):
        rest = uri[len("package://") :]
        for d in package_dirs:
            p = Path(d) / rest
            if p.is_file():
                return p.resolve()
        raise ModelLoadError(
            "cannot resolve a package:// mesh URI",
            found=repr(uri),
            expected=f"a file under one of package_dirs {[str(d) for d in package_dirs]}",
        )
    if uri.startswith("file://"):
        uri = uri[len("file://") :]
    p = Path(uri)
    return (p if p.is_absolute() else base_dir / p).resolve()


def urdf_for_mujoco(path, package_dirs=()) -> str:
    """URDF text for ``mujoco.MjModel.from_xml_string`` (see the module docstring)."""
    path = Path(path).resolve()
    try:
        root = ET.parse(path).getroot()
    except (ET.ParseError, OSError) as exc:
        raise ModelLoadError(
            "cannot parse the URDF file", file=path, found=str(exc), expected="well-formed URDF XML"
        ) from exc
    for link in root.iter("link"):
        for vis in link.findall("visual"):
            link.remove(vis)
    for mesh in root.iter("mesh"):
        fn = mesh.get("filename")
        if fn:
            mesh.set("filename", str(resolve_package_uri(fn, package_dirs, path.parent)))
    for old in root.findall("mujoco"):
        root.remove(old)
    mj = ET.SubElement(root, "mujoco")
    ET.SubElement(
        mj,
        "compiler",
        {
            "fusestatic": "false",
            "discardvisual": "true",
            "strippath": "false",
            "balanceinertia": "true",
        },
    )
    return ET.tostring(root, encoding="unicode")
