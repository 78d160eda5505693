"""Global data association: the Hungarian method (Kuhn-Munkres, with potentials, O(n^2 m)),
solved apart on each connected group of feasible pairs."""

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
    # The rows and columns that feasible pairs join fall into groups with no feasible pair
    # between them (a stockpile's colours, its far-apart bricks): the most pairs at the least
    # cost is each group's own, so each is solved alone (most are one track and one detection).
    feasible = c < INFEASIBLE
    n_rows = c.shape[0]
    parent = list(range(n_rows + c.shape[1]))  # rows, then columns

    def root(k: int) -> int:
        while parent[k] != k:
            parent[k] = parent[parent[k]]
            k = parent[k]
        return k

    for i, j in zip(*np.nonzero(feasible)):
        a, b = root(int(i)), root(n_rows + int(j))
        if a != b:
            parent[a] = b
    groups: dict[int, tuple[list[int], list[int]]] = {}
    for i in np.flatnonzero(feasible.any(axis=1)):
        groups.setdefault(root(int(i)), ([], []))[0].append(int(i))
    for j in np.flatnonzero(feasible.any(axis=0)):
        groups.setdefault(root(n_rows + int(j)), ([], []))[1].append(int(j))
    pairs = []
    for rows, cols in groups.values():
        if len(rows) == 1 and len(cols) == 1:
            pairs.append((rows[0], cols[0]))
            continue
        block = c[np.ix_(rows, cols)]
        pairs += [(rows[r], cols[k]) for r, k in _hungarian(block)]
    return sorted(pairs)


def _hungarian(c: npt.NDArray[np.float64]) -> list[tuple[int, int]]:
    """linear_sum_assignment's pairs for one group (c: finite or >= INFEASIBLE)."""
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
