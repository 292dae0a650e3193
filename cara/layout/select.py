"""Choosing one robot entry of a layout by id: one function, one error for every command."""

from __future__ import annotations

from cara.errors import LayoutError

__all__ = ["select_robot"]


def select_robot(layout, robot_id: str | None = None, file=None) -> tuple[int, object]:
    """``(index, entry)`` of the robot ``robot_id`` in ``layout.robots`` (``layout``: a
    ``Layout`` or a ``LoadedLayout``, whose path names the file in errors).

    robot_id None picks the only robot. Raises LayoutError (key path ``robots``) for an unknown
    id, naming the choices, or for None when the layout has several robots.
    """
    if file is None:
        file = getattr(layout, "path", None)
    robots = list(getattr(layout, "layout", layout).robots)
    ids = [str(r.id) for r in robots]
    if robot_id is None:
        if len(robots) != 1:
            raise LayoutError(
                "several robots: choose one",
                file=None if file is None else str(file),
                key_path="robots",
                found=str(ids),
                expected="robot=ID",
            )
        return 0, robots[0]
    if robot_id not in ids:
        raise LayoutError(
            "no robot with this id",
            file=None if file is None else str(file),
            key_path="robots",
            found=repr(robot_id),
            expected=f"one of {ids}",
        )
    i = ids.index(robot_id)
    return i, robots[i]
