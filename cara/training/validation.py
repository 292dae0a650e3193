"""Validation scenario sets from ``cara.scenarios`` for an environment's cell.

``cara.scenarios.generate`` needs a :class:`~cara.scenarios.context.ScenarioContext` (normally
built from a layout and a reach grid). For the bundled training configs there is no layout, so
:func:`cara.envs.scenario_source.cell_context` builds one from the env's
:class:`~cara.envs.cells.CellSpec` -- the same context the env's own training sampler uses
(goal box, table, home keep-out, winnability check): the validation goals are the 5 cm grid
points of the goal box that the arm reaches without contact, and every scenario has a
contact-free goal configuration.
"""

from __future__ import annotations

import numpy as np

from cara.envs.scenario_source import cell_context

__all__ = ["cell_context", "validation_scenarios"]


def validation_scenarios(env, strategy: str, episodes: int | None, seed: int = 0) -> list:
    """The ``cara.scenarios`` validation set (5 cm goal grid) of ``strategy`` for ``env``.

    episodes : None for the whole set, else that many scenarios at evenly spaced indices of it
        (a spatially spread subset of the grid, the same every call).
    Returns a list of :class:`cara.scenarios.Scenario`.
    """
    from cara.scenarios import generate

    scen = generate(cell_context(env), strategy, "validation", None, seed)
    n = len(scen)
    if episodes is None or episodes >= n:
        idx = np.arange(n)
    else:
        idx = np.unique(np.linspace(0, n - 1, episodes).round().astype(int))
    return [scen[int(i)] for i in idx]
