"""A capsule model of a person, sized from stature, and its pose over time.

Body frame: origin on the floor under the pelvis, x forward, y to the person's left, z up,
metres. Landmark heights are fractions of the barefoot stature H after Drillis & Contini (1966),
as reproduced by Winter [M: from the reference notes, not re-checked against the source]: eye
0.936, chin 0.870, shoulder 0.818, chest 0.720, elbow 0.630, hip 0.530, wrist 0.485, fingertip
0.377, knee 0.285, ankle 0.039. Widths and radii are cara defaults chosen to **over-approximate**
the body (a capsule covers the limb with clothing); they are not anthropometric data.

Pose parameters (see :class:`~cara.scenarios.types.HumanMotion`): ``root`` (floor point under
the pelvis, cell frame), ``yaw`` (heading, rad), ``lean`` (forward bend of the trunk about the hip
axis, rad) and ``hand_target`` (where the right hand reaches, cell frame; NaN: arms hang). A
reaching arm is straight, from the shoulder towards the target, and at most as long as the arm;
the left arm always hangs.
"""

from __future__ import annotations

import numpy as np

__all__ = ["CAPSULE_REGIONS", "CAPSULE_NAMES", "body_capsules", "motion_capsules_at"]

# name, ISO/TS 15066 region id, endpoint a, endpoint b (fractions of H: x, y, z), radius / H.
# Endpoints named "R_SHOULDER" etc. are filled in from the landmarks below.
_HIP_Y = 0.05
_SHOULDER_Y = 0.129
_LAND = {
    "head_top": 1.0,
    "eye": 0.936,
    "chin": 0.870,
    "shoulder": 0.818,
    "chest": 0.720,
    "elbow": 0.630,
    "hip": 0.530,
    "wrist": 0.485,
    "fingertip": 0.377,
    "knee": 0.285,
    "ankle": 0.039,
}

# (name, region, a (x, y, z)/H, b (x, y, z)/H, radius/H, part): part says how the capsule moves:
# "trunk" rotates with the lean about the hip axis, "leg" stays, "r_arm" / "l_arm" follow the arm.
_CAPSULES = (
    ("skull", "skull_forehead", (0.0, 0.0, 0.905), (0.0, 0.0, 0.94), 0.062, "trunk"),
    ("face", "face", (0.04, 0.0, 0.88), (0.04, 0.0, 0.93), 0.05, "trunk"),
    ("neck", "neck", (0.0, 0.0, 0.818), (0.0, 0.0, 0.875), 0.035, "trunk"),
    ("shoulders", "back_shoulders", (-0.01, -0.10, 0.80), (-0.01, 0.10, 0.80), 0.045, "trunk"),
    ("chest", "chest", (0.0, -0.07, 0.73), (0.0, 0.07, 0.73), 0.075, "trunk"),
    ("abdomen", "abdomen", (0.0, -0.06, 0.63), (0.0, 0.06, 0.63), 0.075, "trunk"),
    ("pelvis", "pelvis", (0.0, -0.06, 0.54), (0.0, 0.06, 0.54), 0.075, "leg"),
    ("r_upper_arm", "upper_arms_elbows", None, None, 0.032, "r_arm_upper"),
    ("l_upper_arm", "upper_arms_elbows", None, None, 0.032, "l_arm_upper"),
    ("r_lower_arm", "lower_arms_wrists", None, None, 0.027, "r_arm_lower"),
    ("l_lower_arm", "lower_arms_wrists", None, None, 0.027, "l_arm_lower"),
    ("r_hand", "hands_fingers", None, None, 0.03, "r_arm_hand"),
    ("l_hand", "hands_fingers", None, None, 0.03, "l_arm_hand"),
    ("r_thigh", "thighs_knees", (0.0, -_HIP_Y, 0.53), (0.0, -_HIP_Y, 0.285), 0.05, "leg"),
    ("l_thigh", "thighs_knees", (0.0, _HIP_Y, 0.53), (0.0, _HIP_Y, 0.285), 0.05, "leg"),
    ("r_lower_leg", "lower_legs", (0.0, -_HIP_Y, 0.285), (0.0, -_HIP_Y, 0.02), 0.038, "leg"),
    ("l_lower_leg", "lower_legs", (0.0, _HIP_Y, 0.285), (0.0, _HIP_Y, 0.02), 0.038, "leg"),
)

#: Capsule names, in the order of ``body_capsules``' C axis.
CAPSULE_NAMES: tuple[str, ...] = tuple(c[0] for c in _CAPSULES)
#: ISO/TS 15066 region id of each capsule (cara.body.BODY_REGIONS ids).
CAPSULE_REGIONS: tuple[str, ...] = tuple(c[1] for c in _CAPSULES)

_ARM = {"upper": (0.818, 0.630), "lower": (0.630, 0.485), "hand": (0.485, 0.377)}
_ARM_LENGTH = 0.818 - 0.377  # shoulder to fingertip, / H


def _rot_y(points: np.ndarray, angle: np.ndarray, pivot_z: np.ndarray) -> np.ndarray:
    """Rotate body-frame points (N, P, 3) forward by ``angle`` (N,) about the y axis at z=pivot."""
    c, s = np.cos(angle)[:, None], np.sin(angle)[:, None]
    x, y, z = points[..., 0], points[..., 1], points[..., 2] - pivot_z[:, None]
    # Forward bend: the top of the trunk moves to +x.
    return np.stack([c * x + s * z, y, -s * x + c * z + pivot_z[:, None]], axis=-1)


def body_capsules(
    stature: np.ndarray,
    root: np.ndarray,
    yaw: np.ndarray,
    lean: np.ndarray,
    hand_target: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Capsules of N people in given poses.

    stature : (N,) float, metres. root : (N, 3) float, metres, cell frame (floor point).
    yaw, lean : (N,) float, rad. hand_target : (N, 3) float, metres, cell frame, NaN rows: hang.
    Returns ``segments`` (N, C, 2, 3) float (metres, cell frame) and ``radii`` (N, C) float
    (metres), C = len(CAPSULE_NAMES), regions in :data:`CAPSULE_REGIONS`.
    """
    h = np.asarray(stature, dtype=float).reshape(-1)
    n = len(h)
    root = np.asarray(root, dtype=float).reshape(n, 3)
    yaw = np.asarray(yaw, dtype=float).reshape(n)
    lean = np.asarray(lean, dtype=float).reshape(n)
    target = np.asarray(hand_target, dtype=float).reshape(n, 3)
    hip_z = _LAND["hip"] * h
    c_count = len(_CAPSULES)
    seg = np.zeros((n, c_count, 2, 3))
    radii = np.empty((n, c_count))
    # Shoulders in the body frame after the lean.
    shoulders = np.array([[0.0, -_SHOULDER_Y, _LAND["shoulder"]], [0.0, _SHOULDER_Y, 0.818]])
    sh = _rot_y(shoulders[None] * h[:, None, None], lean, hip_z)  # (N, 2, 3)
    cy, sy = np.cos(yaw), np.sin(yaw)
    # Right-arm direction in the body frame: towards the target, or hanging.
    t_local = target - root
    t_body = np.stack(
        [
            cy * t_local[:, 0] + sy * t_local[:, 1],
            -sy * t_local[:, 0] + cy * t_local[:, 1],
            t_local[:, 2],
        ],
        axis=1,
    )
    reach = np.all(np.isfinite(target), axis=1)
    d = t_body - sh[:, 0]
    dist = np.linalg.norm(d, axis=1)
    down = np.array([0.0, 0.0, -1.0])
    r_dir = np.where(
        (reach & (dist > 1e-9))[:, None], d / np.maximum(dist, 1e-9)[:, None], down[None]
    )
    r_len = np.where(reach, np.minimum(dist, _ARM_LENGTH * h), _ARM_LENGTH * h)
    for c, (_name, _region, a, b, r, part) in enumerate(_CAPSULES):
        radii[:, c] = r * h
        if a is not None:
            pts = np.array([a, b])[None] * h[:, None, None]
            if part == "trunk":
                pts = _rot_y(pts, lean, hip_z)
            seg[:, c] = pts
            continue
        side, _, piece = part.split("_")
        z0, z1 = _ARM[piece]
        f0 = (0.818 - z0) / _ARM_LENGTH
        f1 = (0.818 - z1) / _ARM_LENGTH
        if side == "r":
            start, direction, length = sh[:, 0], r_dir, r_len
        else:
            start, direction, length = sh[:, 1], np.broadcast_to(down, (n, 3)), _ARM_LENGTH * h
        seg[:, c, 0] = start + direction * (f0 * length)[:, None]
        seg[:, c, 1] = start + direction * (f1 * length)[:, None]
    # Body frame -> cell frame: rotate by yaw about z, translate to root.
    x, y = seg[..., 0].copy(), seg[..., 1].copy()
    seg[..., 0] = cy[:, None, None] * x - sy[:, None, None] * y + root[:, 0, None, None]
    seg[..., 1] = sy[:, None, None] * x + cy[:, None, None] * y + root[:, 1, None, None]
    seg[..., 2] += root[:, 2, None, None]
    return seg, radii


def motion_capsules_at(motion, t: float) -> tuple[np.ndarray, np.ndarray, tuple[str, ...]]:
    """Capsules of a :class:`~cara.scenarios.types.HumanMotion` at time ``t`` (s).

    Pose parameters are interpolated linearly between samples (yaw along the shorter arc; the
    hand target switches at the later sample when one side is NaN). Returns ``(segments (C, 2, 3),
    radii (C,), regions)``.
    """
    times = motion.times
    t = float(np.clip(t, times[0], times[-1]))
    j = int(np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(times) - 1))
    k = min(j + 1, len(times) - 1)
    w = 0.0 if k == j else (t - times[j]) / (times[k] - times[j])
    root = (1 - w) * motion.root[j] + w * motion.root[k]
    dyaw = np.angle(np.exp(1j * (motion.yaw[k] - motion.yaw[j])))
    yaw = motion.yaw[j] + w * dyaw
    lean = (1 - w) * motion.lean[j] + w * motion.lean[k]
    a, b = motion.hand_target[j], motion.hand_target[k]
    if np.all(np.isfinite(a)) and np.all(np.isfinite(b)):
        target = (1 - w) * a + w * b
    else:
        target = b if w > 0.5 else a
    seg, radii = body_capsules(
        np.array([motion.stature]), root[None], np.array([yaw]), np.array([lean]), target[None]
    )
    return seg[0], radii[0], CAPSULE_REGIONS
