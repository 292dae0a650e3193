"""Software joint limits intersected with the hardware limits (rad, m for prismatic joints):
the one rule for loading a model (``joint_limits`` of a layout) and for
:meth:`cara.robots.model.RobotModel.with_limits`."""

from __future__ import annotations

from cara.errors import ModelLoadError

__all__ = ["apply_limits"]


def apply_limits(backend_names, lo, hi, kinds, joint_limits, file, key_path="joint_limits"):
    """(lo, hi, warnings): the hardware limits ``lo``, ``hi`` (nq,) intersected with the
    software ``joint_limits`` {joint: (lo, hi)} (rad or m); ModelLoadError naming the joint
    for an unknown joint, lo > hi or a range outside the hardware."""
    lo, hi = lo.copy(), hi.copy()
    warnings = []
    for name, rng in (joint_limits or {}).items():
        if name not in backend_names:
            raise ModelLoadError(
                "unknown joint in joint_limits",
                file=file,
                key_path=f"{key_path}.{name}",
                found=repr(name),
                expected=f"one of {list(backend_names)}",
            )
        i = backend_names.index(name)
        a, b = (float(v) for v in rng)
        unit = "m" if kinds[i] == "prismatic" else "rad"
        if not a <= b:
            raise ModelLoadError(
                "joint limit lower bound above upper bound",
                file=file,
                key_path=f"{key_path}.{name}",
                found=f"[{a}, {b}] {unit}",
                expected="lo <= hi",
            )
        if b < lo[i] or a > hi[i]:
            raise ModelLoadError(
                "software limit outside the hardware range",
                file=file,
                key_path=f"{key_path}.{name}",
                found=f"[{a:.6g}, {b:.6g}] {unit}",
                expected=f"a range overlapping the hardware [{lo[i]:.6g}, {hi[i]:.6g}] {unit}",
            )
        if a < lo[i] or b > hi[i]:
            warnings.append(
                f"{key_path}.{name}: software limit [{a:.6g}, {b:.6g}] {unit} exceeds the "
                f"hardware range [{lo[i]:.6g}, {hi[i]:.6g}] {unit}; using the intersection"
            )
        lo[i], hi[i] = max(lo[i], a), min(hi[i], b)
    return lo, hi, warnings
