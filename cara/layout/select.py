"""Choosing one robot entry, or one task and its robot, of a layout by id: one function each,
one error for every command (the envs, ``cara scenarios``, ``cara verify``, ``cara train``)."""

from __future__ import annotations

from typing import NamedTuple

from cara.errors import LayoutError

__all__ = ["TaskChoice", "select_robot", "select_task"]


def _file(layout, file) -> str | None:
    file = getattr(layout, "path", None) if file is None else file
    return None if file is None else str(file)


def _choose(items, ident: str | None, what: str, key_path: str, file: str | None, none: str):
    """``(index, item)`` of the item ``ident`` among ``items`` (the only one for None); ``none``
    is the expected text when there is no item at all."""
    ids = [str(it.id) for it in items]
    if ident is None:
        if len(items) == 1:
            return 0, items[0]
        raise LayoutError(
            f"several {what}s: choose one" if items else f"no {what}",
            file=file,
            key_path=key_path,
            found=str(ids) if items else "none",
            expected=f"{what}=ID (--{what} ID)" if items else none,
        )
    if ident not in ids:
        raise LayoutError(
            f"no {what} with this id",
            file=file,
            key_path=key_path,
            found=repr(ident),
            expected=f"one of {ids}",
        )
    i = ids.index(ident)
    return i, items[i]


def select_robot(layout, robot_id: str | None = None, file=None) -> tuple[int, object]:
    """``(index, entry)`` of the robot ``robot_id`` in ``layout.robots`` (``layout``: a
    ``Layout`` or a ``LoadedLayout``, whose path names the file in errors).

    robot_id None picks the only robot. Raises LayoutError (key path ``robots``) for an unknown
    id, naming the choices, or for None when the layout has several robots.
    """
    robots = list(getattr(layout, "layout", layout).robots)
    return _choose(robots, robot_id, "robot", "robots", _file(layout, file), "a robot")


class TaskChoice(NamedTuple):
    """A layout task and its robot: indices into ``layout.tasks`` / ``layout.robots``."""

    task_index: int
    task: object
    robot_index: int
    robot: object


def select_task(
    layout, robot_id: str | None = None, task_id: str | None = None, file=None
) -> TaskChoice:
    """The task ``task_id`` of a layout and its robot (``layout``: a ``Layout`` or a
    ``LoadedLayout``, whose path names the file in errors).

    ``task_id`` None: the only task of ``robot_id`` (of the whole layout when ``robot_id`` is
    None too). ``robot_id`` None: the task's robot. Raises LayoutError (key path ``tasks``) for
    an unknown id naming the choices, for None when there are several tasks or none, and for a
    task of another robot than ``robot_id``; :func:`select_robot`'s errors for the robot.
    """
    file = _file(layout, file)
    tasks = list(getattr(getattr(layout, "layout", layout), "tasks", None) or [])
    if robot_id is not None:
        select_robot(layout, robot_id, file)  # an unknown robot id is named as such
    mine = tasks if robot_id is None else [t for t in tasks if str(t.robot) == robot_id]
    if task_id is None:
        expected = "a task with a region box" + ("" if robot_id is None else " for this robot")
        ti, task = _choose(mine, None, "task", "tasks", file, expected)
        ti = next(i for i, t in enumerate(tasks) if t is task)
    else:
        ti, task = _choose(tasks, task_id, "task", "tasks", file, "a task with a region box")
        if robot_id is not None and str(task.robot) != robot_id:
            raise LayoutError(
                "the task belongs to another robot",
                file=file,
                key_path=f"tasks[{ti}].robot",
                found=repr(str(task.robot)),
                expected=repr(robot_id),
            )
    ri, robot = select_robot(layout, str(task.robot), file)
    return TaskChoice(ti, task, ri, robot)
