"""Loading robot models: built-ins, URDF, MJCF, and layout robot entries.

Software joint limits (layout ``joint_limits``) are intersected with the hardware limits.
A software limit *wider* than the hardware is legal (the hardware stops first) and gives a
warning in ``RobotModel.warnings``; an unknown joint, lo > hi, or a software range that
does not overlap the hardware range raises :class:`~cara.errors.ModelLoadError`.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from cara.errors import ModelLoadError
from cara.robots.builtin import BuiltinModel, builtin_entry
from cara.robots.chain import TOOL_LINK, JointInfo
from cara.robots.limits import apply_limits, layout_limits
from cara.robots.mesh_files import read_mesh
from cara.robots.meshes import box_mesh, capsule_mesh, sphere_mesh
from cara.robots.model import RobotModel, RobotSource, ToolGeometry

__all__ = [
    "load_builtin",
    "load_robot_entry",
    "load_urdf",
    "load_mjcf",
    "load_robot",
    "tool_from_spec",
]

_FLANGE_GUESSES = ("tool0", "flange", "ee_link", "tcp", "end_effector")


def _field(obj, key, default=None):
    """Read ``key`` from a dict or an attribute of a (pydantic) object."""
    if obj is None:
        return default
    if isinstance(obj, Mapping):
        return obj.get(key, default)
    return getattr(obj, key, default)


def _exactly_one(spec, keys: tuple[str, ...], what: str, file, key_path: str) -> str:
    """The one of ``keys`` that ``spec`` gives (not None); ModelLoadError at ``key_path``
    naming ``what`` needs it when none or several are given."""
    given = [k for k in keys if _field(spec, k) is not None]
    if len(given) != 1:
        raise ModelLoadError(
            f"{what} needs exactly one of {', '.join(keys)}",
            file=file,
            key_path=key_path,
            found=str(given or "none"),
            expected=f"exactly one of {' | '.join(keys)}",
        )
    return given[0]


def _pose_matrix(xyz, rpy_deg) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = Rotation.from_euler(
        "xyz", np.asarray(rpy_deg, dtype=float), degrees=True
    ).as_matrix()
    T[:3, 3] = np.asarray(xyz, dtype=float)
    return T


def tool_from_spec(spec, *, root=None, file=None, key_path: str = "tool") -> ToolGeometry | None:
    """A :class:`ToolGeometry` from a layout ``tool`` block (dict or object), or None.

    capsule {length, radius}: all points within radius of the segment z = 0..length, TCP at
    z = length. box {size}: from the flange, centred on z, TCP at z = size[2].
    sphere {radius}: ball touching the flange, centre z = radius, TCP at z = 2 radius.
    mesh {file, scale}: in the flange frame as given, TCP at (0, 0, max z of the mesh);
    a relative file resolves against ``root``. offset {xyz, rpy degrees} (optional): places
    the shape and its TCP in the flange frame.
    """
    if spec is None or isinstance(spec, ToolGeometry):
        return spec
    mass = float(_field(spec, "mass", 0.0) or 0.0)
    edges = _field(spec, "edges")
    kind = _exactly_one(spec, ("capsule", "box", "sphere", "mesh"), "a tool", file, key_path)
    s = _field(spec, kind)
    try:
        if kind == "capsule":
            L, r = float(_field(s, "length")), float(_field(s, "radius"))
            mesh, tip = capsule_mesh(r, (0, 0, 0), (0, 0, L)), np.array([0, 0, L])
        elif kind == "box":
            size = np.asarray(_field(s, "size"), dtype=float).reshape(3)
            mesh, tip = box_mesh(size, (0, 0, size[2] / 2)), np.array([0, 0, size[2]])
        elif kind == "sphere":
            r = float(_field(s, "radius"))
            mesh, tip = sphere_mesh(r, (0, 0, r)), np.array([0, 0, 2 * r])
        else:
            scale = _field(s, "scale", 1.0)
            mpath = Path(_field(s, "file"))
            if not mpath.is_absolute() and root is not None:
                mpath = Path(root) / mpath
            mesh = read_mesh(mpath, 1.0 if scale is None else scale, error=ModelLoadError)
            tip = np.array([0, 0, float(mesh.vertices[:, 2].max())])
    except (TypeError, ValueError) as exc:
        raise ModelLoadError(
            "bad tool dimensions",
            file=file,
            key_path=f"{key_path}.{kind}",
            found=repr(s),
            expected="positive numbers in metres",
        ) from exc
    offset = _field(spec, "offset")
    if offset is not None:
        if callable(getattr(offset, "matrix", None)):
            T = np.asarray(offset.matrix(), dtype=float)
        else:
            T = _pose_matrix(_field(offset, "xyz", (0, 0, 0)), _field(offset, "rpy", (0, 0, 0)))
        mesh = mesh.copy()
        mesh.apply_transform(T)
        tip = T[:3, :3] @ tip + T[:3, 3]
    return ToolGeometry(kind=kind, mesh=mesh, tip=tip, mass=mass, edges=edges)


def _assemble(
    backend,
    *,
    name,
    source,
    flange=None,
    flange_offset=None,
    base=None,
    joint_limits=None,
    tool=None,
    payload=None,
    datasheet=None,
    file,
    key_path="joint_limits",
    notes=(),
) -> RobotModel:
    """The :class:`RobotModel` of a pinocchio backend: chain, collision geometry, effective
    limits (hardware ∩ ``joint_limits``, rad or m), the tool mounted at ``flange_offset``
    (4, 4) in the flange link frame (default identity) and the TCP frame with tool and
    payload masses (kg) at it."""
    links, chain = backend.chain()
    geoms = backend.geometries()
    hw_lo, hw_hi, kinds = backend.hardware_limits()
    flange_offset = np.eye(4) if flange_offset is None else flange_offset
    if flange is None:
        flange = _guess_flange(links, chain)
    if flange not in links:
        raise ModelLoadError(
            "unknown flange link", file=file, found=repr(flange), expected=f"one of {list(links)}"
        )
    lo, hi, warnings = apply_limits(
        backend.joint_names, hw_lo, hw_hi, kinds, joint_limits, file, key_path
    )
    tool = tool_from_spec(tool, file=file)
    approximations = [
        "collision primitives are tessellated circumscribed (meshes contain the true shapes)",
        *notes,
    ]
    if any(k == "continuous" for k in kinds):
        approximations.append("continuous joints are limited to one turn [-pi, pi]")
    if tool is not None:
        chain = chain + (
            JointInfo(
                name="tool_mount",
                kind="fixed",
                parent=flange,
                child=TOOL_LINK,
                origin=flange_offset,
                axis=np.zeros(3),
                lower=0.0,
                upper=0.0,
                index=-1,
            ),
        )
        links = links + (TOOL_LINK,)
        approximations.append(f"tool '{tool.kind}' and payload are point masses at the TCP")
    tip = tool.tip if tool is not None else np.zeros(3)
    tcp = np.array(flange_offset, dtype=float)
    tcp[:3, 3] = tcp[:3, :3] @ tip + tcp[:3, 3]
    mass = (tool.mass if tool is not None else 0.0) + float(payload or 0.0)
    backend = backend.with_tcp(flange, tcp, mass)
    return RobotModel(
        name=name,
        backend=backend,
        source=source,
        base=np.eye(4) if base is None else np.asarray(base, dtype=float),
        links=links,
        chain=chain,
        geometries=geoms,
        hardware_lower=hw_lo,
        hardware_upper=hw_hi,
        lower=lo,
        upper=hi,
        flange_link=flange,
        flange_offset=flange_offset,
        tool=tool,
        payload=float(payload or 0.0),
        datasheet=datasheet,
        warnings=tuple(warnings),
        approximations=tuple(approximations),
    )


def _guess_flange(links, chain) -> str:
    movers = [j for j in chain if j.index >= 0]
    last = max(movers, key=lambda j: j.index)
    after = {last.child}
    for j in chain:
        if j.index < 0 and j.parent in after:
            after.add(j.child)
    for g in _FLANGE_GUESSES:
        if g in after:
            return g
    return last.child


#: Description kinds: (name in messages, what an existing file is).
_FILE_KINDS = {
    "urdf": ("URDF", "an existing .urdf file"),
    "mjcf": ("MJCF", "an existing MJCF .xml file"),
}


def _backend(kind: str, path: Path, dirs: tuple[Path, ...], locked_joints):
    """The pinocchio backend of the description ``path`` (``kind`` 'urdf' | 'mjcf';
    ``package://`` URIs against ``dirs``) with ``locked_joints`` {joint: value} (rad or m)
    held fixed."""
    from cara.robots.pin_model import PinBackend

    backend = PinBackend.from_urdf(path, dirs) if kind == "urdf" else PinBackend.from_mjcf(path)
    return backend.locked(dict(locked_joints or {}))


def _load_file(kind: str, path, package_dirs=(), locked_joints=None, **options) -> RobotModel:
    """A robot description file of ``kind`` 'urdf' | 'mjcf' (:func:`load_urdf`,
    :func:`load_mjcf`); ``options`` as those take them."""
    what, expected = _FILE_KINDS[kind]
    path = Path(path).resolve()
    if not path.is_file():
        raise ModelLoadError(
            f"{what} file not found", file=path, found="no such file", expected=expected
        )
    dirs = tuple(Path(p).resolve() for p in package_dirs)
    return _assemble(
        _backend(kind, path, dirs, locked_joints),
        name=options.pop("name", None) or path.stem,
        source=RobotSource(kind, path, dirs),
        file=path,
        **options,
    )


def load_urdf(path, package_dirs=(), **options) -> RobotModel:
    """Load a URDF (``package://`` resolved through ``package_dirs``).

    Keyword options (all optional): name (default: the file's stem); flange : link where a
    tool mounts and the TCP sits (default: 'tool0', 'flange', ... after the last joint, else
    the last joint's child); base : (4, 4) cell pose of the URDF world; joint_limits :
    {joint: (lo, hi)} software limits, rad or m; tool : layout tool block or
    :class:`ToolGeometry`; payload : kg.
    """
    return _load_file("urdf", path, package_dirs, **options)


def load_mjcf(path, *, locked_joints=None, **options) -> RobotModel:
    """Load an MJCF file with pinocchio's MJCF parser (``buildModelFromMJCF``; collision
    geometry from ``buildGeomFromMJCF``). Options as :func:`load_urdf`; locked_joints :
    {joint: value} held fixed (rad or m)."""
    return _load_file("mjcf", path, (), locked_joints, **options)


def load_builtin(name: str, **options) -> RobotModel:
    """Load a built-in model (see ``BUILTIN_MODELS`` / ``cara robots``).

    Keyword options (all optional): base : (4, 4) cell pose of the robot base (default
    identity); joint_limits : {joint: (lo, hi)} rad or m; tool : layout tool block or
    ToolGeometry; payload : kg.
    """
    entry: BuiltinModel = builtin_entry(name)
    path = entry.description_path()
    dirs = entry.package_dirs()
    offset = np.eye(4)
    offset[:3, :3] = Rotation.from_euler("xyz", entry.flange_rpy, degrees=True).as_matrix()
    notes = tuple(entry.datasheet.notes)
    if entry.locked_joints:
        notes += (f"joints held fixed: {dict(entry.locked_joints)}",)
    return _assemble(
        _backend(entry.kind, path, dirs, entry.locked_joints),
        name=name,
        source=RobotSource("builtin", path, dirs, model=name),
        flange=entry.flange,
        flange_offset=offset,
        datasheet=entry.datasheet,
        file=path,
        notes=notes,
        **options,
    )


def load_robot(spec, root, *, file=None, key_path: str = "robot") -> RobotModel:
    """Load a layout robot entry (dict or the cara.layout pydantic model, read duck-typed).

    spec fields: id, model | urdf | mjcf, package_dirs, base {xyz, rpy degrees},
    joint_limits {joint: [lo, hi]} (degrees for revolute joints, metres for prismatic),
    tool, payload. Relative paths resolve against ``root``. ``file`` / ``key_path`` name
    the layout and the entry in error messages (e.g. ``robots[0]``).
    """
    root = Path(root)
    rid = _field(spec, "id") or "robot"
    kind = _exactly_one(spec, ("model", "urdf", "mjcf"), "a robot", file, key_path)
    base = _field(spec, "base")
    if base is None:
        T = np.eye(4)
    elif callable(getattr(base, "matrix", None)):
        T = np.asarray(base.matrix(), dtype=float)
    else:
        T = _pose_matrix(
            _field(base, "xyz", (0, 0, 0)), _field(base, "rpy", (0, 0, 0)) or (0, 0, 0)
        )
    payload = _field(spec, "payload")
    tool = tool_from_spec(_field(spec, "tool"), root=root, file=file, key_path=f"{key_path}.tool")
    deg_limits = dict(_field(spec, "joint_limits") or {})

    def build(limits):
        options = {"base": T, "joint_limits": limits, "tool": tool, "payload": payload}
        if kind == "model":
            return load_builtin(str(_field(spec, "model")), **options)
        dirs = (_field(spec, "package_dirs") or ()) if kind == "urdf" else ()
        return _load_file(
            kind, root / _field(spec, kind), [root / d for d in dirs], name=rid, **options
        )

    try:
        if not deg_limits:
            return build(None)
        # the limits are checked and converted against the model loaded without them
        return build(layout_limits(build(None), deg_limits, file, f"{key_path}.joint_limits"))
    except ModelLoadError as exc:
        if exc.file is None and file is not None:
            exc.file = file
            if exc.key_path and not exc.key_path.startswith(key_path):
                exc.key_path = f"{key_path}.{exc.key_path}"
            exc.issues = []
            exc.__post_init__()
        raise


def load_robot_entry(loaded, index: int, spec=None) -> RobotModel:
    """Robot ``index`` of a loaded layout (``cara.layout.LoadedLayout``): the one reader of a
    layout's robot entry, for the assessment, ``cara scenarios``, ``cara verify`` and the envs.

    spec : the entry to load instead of ``loaded.layout.robots[index]`` (an edited copy, e.g.
    with a default payload or narrowed limits). Errors name the layout file and the key path
    ``robots[index]...``; a model error about another file (the URDF, MJCF or a mesh) is
    re-raised naming the layout and the robot entry's source key, with that file in the
    message. Raises :class:`~cara.errors.ModelLoadError`.
    """
    from cara.errors import Issue

    if spec is None:
        spec = loaded.layout.robots[index]
    try:
        return load_robot(spec, loaded.root, file=loaded.path, key_path=f"robots[{index}]")
    except ModelLoadError as exc:
        if exc.file is None or Path(exc.file) == Path(loaded.path):
            raise
        key = f"robots[{index}]." + next(
            (k for k in ("urdf", "mjcf", "model") if _field(spec, k)), "model"
        )
        issues = [
            Issue(
                key,
                f"in {exc.file}"
                + (f":{it.line}" if it.line is not None else "")
                + (f" ({it.key_path})" if it.key_path else "")
                + f": {it.message}",
                it.found,
                it.expected,
            )
            for it in exc.issues
        ]
        raise ModelLoadError(str(exc), file=loaded.path, issues=issues) from None
