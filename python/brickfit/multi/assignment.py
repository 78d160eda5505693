"""Global data association: the Hungarian method (Kuhn-Munkres, with potentials, O(n^2 m))."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

INFEASIBLE = 1e9  # a cost at or above this is a pair the gate forbids


def linear_sum_assignment(cost: npt.ArrayLike) -> list[tuple[int, int]]:
    """The pairs (row, column) of least total cost, each row and column used at most once;
    pairs whose cost is INFEASIBLE or more are left out (the row or column stays unassigned)."""
    c = np.asarray(cost, dtype=np.float64)
    if c.ndim != 2:
        raise ValueError(f"cost: expected a 2-D array, got shape {c.shape}")
    if c.size == 0:
        return []
    if not np.all(np.isfinite(c) | (c >= INFEASIBLE)):
        raise ValueError("cost: expected finite costs (or >= INFEASIBLE for forbidden pairs)")
    transposed = c.shape[0] > c.shape[1]
    a = np.minimum(c.T if transposed else c, INFEASIBLE)
    n, m = a.shape  # n <= m
    u, v = np.zeros(n + 1), np.zeros(m + 1)
    p = np.zeros(m + 1, np.int64)    # p[j]: the row (1-based) assigned to column j
    way = np.zeros(m + 1, np.int64)
    for i in range(1, n + 1):
        p[0] = i
        j0 = 0
        minv = np.full(m + 1, np.inf)
        used = np.zeros(m + 1, bool)
        while True:
            used[j0] = True
            i0 = p[j0]
            cur = a[i0 - 1] - u[i0] - v[1:]
            free = ~used[1:]
            better = free & (cur < minv[1:])
            minv[1:][better] = cur[better]
            way[1:][better] = j0
            candidates = np.where(free, minv[1:], np.inf)
            j1 = int(np.argmin(candidates)) + 1
            delta = candidates[j1 - 1]
            u[p[used]] += delta
            v[used] -= delta
            minv[1:][free] -= delta
            j0 = j1
            if p[j0] == 0:
                break
        while j0:
            j1 = way[j0]
            p[j0] = p[j1]
            j0 = j1
    pairs = []
    for j in range(1, m + 1):
        if p[j] and a[p[j] - 1, j - 1] < INFEASIBLE:
            r, col = p[j] - 1, j - 1
            pairs.append((col, r) if transposed else (r, col))
    return sorted(pairs)
