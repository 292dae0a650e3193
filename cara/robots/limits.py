"""Software joint limits intersected with the hardware limits (rad, m for prismatic joints):
the one rule for loading a model (``joint_limits`` of a layout) and for
:meth:`cara.robots.model.RobotModel.with_limits`, and the one check of a layout's limits
(in the layout's units: degrees for revolute joints, metres for prismatic ones)."""

from __future__ import annotations

import numpy as np

from cara.errors import ModelLoadError

__all__ = ["apply_limits", "layout_limits"]


def _joint_index(names, name, file, key_path) -> int:
    """Index of joint ``name`` in ``names``; ModelLoadError naming the choices."""
    if name not in names:
        raise ModelLoadError(
            "unknown joint in joint_limits",
            file=file,
            key_path=key_path,
            found=repr(name),
            expected=f"one of {list(names)}",
        )
    return list(names).index(name)


def _two_numbers(rng, file, key_path) -> tuple[float, float]:
    """(lo, hi) of a joint limit given as two numbers; ModelLoadError otherwise."""
    try:
        a, b = (float(v) for v in rng)
    except (TypeError, ValueError) as exc:
        raise ModelLoadError(
            "a joint limit is [lo, hi]",
            file=file,
            key_path=key_path,
            found=repr(rng),
            expected="two numbers",
        ) from exc
    return a, b


def _check_range(a, b, hw_lo, hw_hi, file, key_path, unit, to_unit=float) -> None:
    """Refuse a software range [a, b] with a > b or outside the hardware range [hw_lo,
    hw_hi] (all rad or m); the message gives the numbers in ``unit`` (``to_unit`` converts
    one value from rad or m)."""
    shown = f"[{to_unit(a):.6g}, {to_unit(b):.6g}] {unit}"
    if not a <= b:
        raise ModelLoadError(
            "joint limit lower bound above upper bound",
            file=file,
            key_path=key_path,
            found=shown,
            expected="lo <= hi",
        )
    if b < hw_lo or a > hw_hi:
        raise ModelLoadError(
            "software limit outside the hardware range",
            file=file,
            key_path=key_path,
            found=shown,
            expected=(
                f"a range overlapping the hardware [{to_unit(hw_lo):.6g}, {to_unit(hw_hi):.6g}]"
                f" {unit}"
            ),
        )


def apply_limits(backend_names, lo, hi, kinds, joint_limits, file, key_path="joint_limits"):
    """(lo, hi, warnings): the hardware limits ``lo``, ``hi`` (nq,) intersected with the
    software ``joint_limits`` {joint: (lo, hi)} (rad or m); ModelLoadError naming the joint
    for an unknown joint, lo > hi or a range outside the hardware."""
    lo, hi = lo.copy(), hi.copy()
    warnings = []
    for name, rng in (joint_limits or {}).items():
        i = _joint_index(backend_names, name, file, f"{key_path}.{name}")
        a, b = _two_numbers(rng, file, f"{key_path}.{name}")
        unit = "m" if kinds[i] == "prismatic" else "rad"
        _check_range(a, b, lo[i], hi[i], file, f"{key_path}.{name}", unit)
        if a < lo[i] or b > hi[i]:
            warnings.append(
                f"{key_path}.{name}: software limit [{a:.6g}, {b:.6g}] {unit} exceeds the "
                f"hardware range [{lo[i]:.6g}, {hi[i]:.6g}] {unit}; using the intersection"
            )
        lo[i], hi[i] = max(lo[i], a), min(hi[i], b)
    return lo, hi, warnings


def layout_limits(robot, given, file, key_path) -> dict[str, list[float]]:
    """A layout's ``joint_limits`` {joint: [lo, hi]} (degrees for revolute joints, metres for
    prismatic ones) in rad / m for ``robot`` (a :class:`~cara.robots.model.RobotModel` loaded
    without them: its joint names, kinds and hardware limits). ModelLoadError at
    ``key_path.<joint>``, in the layout's units, for an unknown joint, a value that is not
    two numbers, lo > hi or a range outside the hardware."""
    names, kinds = robot.joint_names, robot.kinematic_kinds()
    out = {}
    for jn, rng in given.items():
        i = _joint_index(names, jn, file, f"{key_path}.{jn}")
        vals = list(_two_numbers(rng, file, f"{key_path}.{jn}"))
        prismatic = kinds[i] == "prismatic"
        out[jn] = vals if prismatic else list(np.deg2rad(vals))
        _check_range(
            *(float(v) for v in out[jn]),
            float(robot.hardware_lower[i]),
            float(robot.hardware_upper[i]),
            file,
            f"{key_path}.{jn}",
            "m" if prismatic else "deg",
            float if prismatic else lambda v: float(np.rad2deg(v)),
        )
    return out
