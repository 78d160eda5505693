"""Global data association: the Hungarian method (Kuhn-Munkres, with potentials, O(n^2 m)),
solved apart on each connected group of feasible pairs (C++: ``multi_target.cpp``)."""

from __future__ import annotations

import numpy.typing as npt

from brickfit import _core

INFEASIBLE = _core.INFEASIBLE  # a cost at or above this is a pair the gate forbids


def linear_sum_assignment(cost: npt.ArrayLike) -> list[tuple[int, int]]:
    """The pairs (row, column) of least total cost, each row and column used at most once;
    pairs whose cost is INFEASIBLE or more are left out (the row or column stays unassigned).
    Sorted by row. A bad ``cost`` (not 2-D, ragged, NaN) is a ValueError naming it."""
    return _core.linear_sum_assignment(cost)
