"""The worst effective mass at a robot's TCP, for power and force limiting (ISO/TS 15066).

``RobotModel.worst_effective_mass()`` calls :func:`worst_effective_mass`. Units: kg; the
directions are in the cell frame.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["DIRECTIONS", "EffectiveMassBound", "worst_effective_mass"]

#: Directions (cell frame, not normalised) in which the effective mass at the TCP is evaluated.
DIRECTIONS = np.array(
    [[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 0], [1, -1, 0], [1, 0, 1], [0, 1, 1], [1, 1, 1]],
    dtype=float,
)
DIRECTIONS.setflags(write=False)


@dataclass(frozen=True)
class EffectiveMassBound:
    """``value_kg``: the worst effective mass found; ``cap_kg``: the moving mass it is capped
    at (tool and payload included); ``samples`` configurations × ``directions`` directions."""

    value_kg: float
    cap_kg: float
    samples: int
    directions: int

    def record(self) -> dict:
        """The datasheet record of ``assessment.json`` (``robots[].model.datasheet``)."""
        return {
            "value": round(self.value_kg, 3),
            "unit": "kg",
            "source": f"max over {self.samples} seeded configurations × {self.directions} "
            "directions of 1/(uᵀ J_v M⁻¹ J_vᵀ u) at the TCP (tool and payload included once, "
            "as a point mass at the TCP), capped at the moving mass (tool and payload "
            f"included) = {self.cap_kg:.2f} kg",
        }


def worst_effective_mass(robot, seed: int = 0, n: int = 64) -> EffectiveMassBound:
    """Worst effective mass at the TCP (kg) over ``n`` seeded configurations within the limits
    and the directions of :data:`DIRECTIONS`; capped at the moving mass plus tool and payload
    (near a singularity the effective mass in the blocked direction grows without bound: such
    a contact is quasi-static against the structure, which the clamping check covers); the
    moving mass holds tool and payload once.

    Per configuration one Jacobian and one mass matrix give the TCP's inverse Cartesian inertia
    Λ⁻¹ = J_v M⁻¹ J_vᵀ (3, 3); m_u = 1 / (uᵀ Λ⁻¹ u) for every direction at once (the same
    quantity as ``robot.effective_mass(q, u)``, same samples, so the same worst case)."""
    rng = np.random.default_rng(seed)
    lo, hi = np.asarray(robot.lower), np.asarray(robot.upper)
    lo = np.where(np.isfinite(lo), lo, -np.pi)
    hi = np.where(np.isfinite(hi), hi, np.pi)
    # moving_mass already holds the tool and the payload (the model carries them as a point
    # mass at the TCP): adding them again would count them twice
    cap = float(robot.moving_mass)
    units = DIRECTIONS / np.linalg.norm(DIRECTIONS, axis=1, keepdims=True)  # (8, 3)
    worst = 0.0
    for _ in range(n):
        q = lo + (hi - lo) * rng.random(len(lo))
        try:
            jv = np.asarray(robot.jacobian(q), dtype=float)[:3]  # (3, nq)
            lam_inv = jv @ np.linalg.solve(np.asarray(robot.mass_matrix(q), dtype=float), jv.T)
        except (np.linalg.LinAlgError, ValueError):
            continue
        inv = np.einsum("di,ij,dj->d", units, lam_inv, units)  # (8,) 1/kg
        with np.errstate(divide="ignore"):
            m = np.where(inv > 1e-12, 1.0 / inv, np.inf)
        m = m[np.isfinite(m)]
        if len(m):
            worst = max(worst, float(np.minimum(m, cap).max()))
    worst = worst if worst > 0 else cap
    return EffectiveMassBound(worst, cap, n, len(DIRECTIONS))
