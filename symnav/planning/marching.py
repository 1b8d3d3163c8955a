"""Fast marching on a cost-map window: scikit-fmm's second-order travel time, reimplemented (docs/design.md,
"Planner and local controller"; ANS plans with fast marching, docs/background.md, "Planner").

:func:`travel_time` returns exactly (bit for bit) what ``skfmm.travel_time(phi, speed, dx=1, order=2,
narrow=limit)`` returns for ``phi`` zero at the source and positive elsewhere, lethal cells masked, speed 1 on free
cells and ``1 / inflation_cost`` on inflated ones (``tests/planning`` checks it against scikit-fmm), about twice
as fast: one specialised 2-D kernel on a padded flat grid instead of scikit-fmm's n-dimensional one.

The march freezes, at each step, every narrow-band cell whose tentative value equals the least one (as
scikit-fmm does), then updates the non-frozen 4-neighbours of those cells and, past a frozen neighbour, the narrow
cell two away. An update reads frozen cells only, so the order in which a group is frozen and its neighbours are
updated does not change any value: any exact priority queue gives scikit-fmm's values, not only its own heap. Ours
is a 4-ary heap: half the depth of a binary one, so a pop (which sinks to the bottom) takes half the unpredictable
branches, and the march runs about 1.2x faster on the loop's windows. The update is scikit-fmm's: per axis the
nearer frozen neighbour, second order where the one beyond it is frozen and not farther (the rule as scikit-fmm
writes it), the larger root of the quadratic, and when that has none the least of the one-axis solutions.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from symnav.planning.costmap import INFLATED, LETHAL

_FAR, _NARROW, _FROZEN, _MASKED = 0, 1, 2, 3
_NONE = np.finfo(np.float64).max  # scikit-fmm's "no frozen neighbour on this axis"
_PAD = 2  # masked cells around the window: the stencils reach two cells out


def travel_time(classes: np.ndarray, source: tuple[int, int], inflation_cost: float, limit: float) -> np.ndarray:
    """The travel cost (cells) from window cell ``source`` over the window's ``classes``; inf where unreachable,
    on lethal cells and, for a finite ``limit``, where the march stopped (costs beyond ``limit``)."""
    slow = 1.0 / inflation_cost
    narrow = limit if math.isfinite(limit) else 0.0
    return _march(classes, 1.0 / (slow * slow), int(source[0]), int(source[1]), narrow)


@njit(cache=True, nogil=True)
def _march(classes, inflated_inv_speed_sq, si, sj, narrow):
    h, w = classes.shape
    width = w + 2 * _PAD
    size = (h + 2 * _PAD) * width
    flag = np.full(size, _MASKED, dtype=np.int8)
    slow = np.zeros(size, dtype=np.bool_)
    for i in range(h):
        for j in range(w):
            p = (i + _PAD) * width + j + _PAD
            flag[p] = _MASKED if classes[i, j] == LETHAL else _FAR
            slow[p] = classes[i, j] == INFLATED
    value = np.zeros(size)
    heap = np.empty(h * w, dtype=np.int32)  # the narrow cells, a 4-ary min-heap on their values ...
    key = np.empty(h * w)  # ... kept beside them
    where = np.empty(size, dtype=np.int32)  # a narrow cell's position in the heap
    group = np.empty(h * w, dtype=np.int64)  # the cells frozen together

    def axis(p, step):
        """This axis's terms (a, b, c) of the update's quadratic a t^2 + b t + c, and whether it has any."""
        v1, v2 = _NONE, _NONE
        for d in (-step, step):
            n = p + d
            if flag[n] == _FROZEN and abs(value[n]) < abs(v1):
                v1 = value[n]
                if flag[n + d] == _FROZEN:
                    u = value[n + d]
                    if (u <= v1 and v1 >= 0.0) or (u >= v1 and v1 <= 0.0):
                        v2 = u
        if v2 < _NONE:
            tp = (1.0 / 3.0) * (4.0 * v1 - v2)
            return True, 2.25, -4.5 * tp, 2.25 * (tp * tp)
        if v1 < _NONE:
            return True, 1.0, -2.0 * v1, v1 * v1
        return False, 0.0, 0.0, 0.0

    def root(a, b, c):
        det = b * b - 4.0 * a * c
        return (-b + math.sqrt(det)) / 2.0 / a if det >= 0.0 else np.nan

    def update(p):
        k = inflated_inv_speed_sq if slow[p] else 1.0
        u0, a0, b0, c0 = axis(p, width)
        u1, a1, b1, c1 = axis(p, 1)
        a = b = c = 0.0
        if u0:
            a, b, c = a + a0, b + b0, c + c0
        if u1:
            a, b, c = a + a1, b + b1, c + c1
        t = root(a, b, c - k)
        if t == t:
            return t
        only1 = root(a1, b1, c1 - k) if u1 else np.nan
        only0 = root(a0, b0, c0 - k) if u0 else np.nan
        return only0 if only0 < only1 else only1

    def rise(pos, v):
        """Put the cell at heap position ``pos``, of value ``v``, in its place above."""
        p = heap[pos]
        while pos > 0:
            parent = (pos - 1) >> 2
            if not v < key[parent]:
                break
            heap[pos] = heap[parent]
            key[pos] = key[parent]
            where[heap[pos]] = pos
            pos = parent
        heap[pos] = p
        key[pos] = v
        where[p] = pos

    def sink(pos, n, v):
        """Put the cell at heap position ``pos``, of value ``v``, in its place below (heap of ``n`` cells)."""
        p = heap[pos]
        while True:
            first = 4 * pos + 1
            if first >= n:
                break
            child, least = first, key[first]
            for c in range(first + 1, min(first + 4, n)):
                if key[c] < least:
                    child, least = c, key[c]
            if not least < v:
                break
            heap[pos] = heap[child]
            key[pos] = least
            where[heap[pos]] = pos
            pos = child
        heap[pos] = p
        key[pos] = v
        where[p] = pos

    group[0] = (si + _PAD) * width + sj + _PAD
    flag[group[0]] = _FROZEN
    n_group, n_heap = 1, 0
    while n_group > 0:
        for g in range(n_group):
            for d in (-width, width, -1, 1):
                p = group[g] + d
                if flag[p] == _FROZEN:  # second order: the narrow cell two away, past a frozen neighbour
                    p += d
                    if flag[p] != _NARROW:
                        continue
                elif flag[p] == _MASKED:
                    continue
                t = update(p)
                if t == 0.0:
                    continue
                if flag[p] == _FAR:
                    flag[p] = _NARROW
                    value[p] = t
                    heap[n_heap] = p
                    n_heap += 1
                    rise(n_heap - 1, t)
                elif t < value[p]:
                    value[p] = t
                    rise(where[p], t)
                else:
                    value[p] = t
                    sink(where[p], n_heap, t)
        n_group = 0
        if n_heap == 0 or (narrow != 0.0 and key[0] > narrow):
            break
        least = key[0]
        while n_heap > 0 and key[0] == least:
            group[n_group] = heap[0]
            n_group += 1
            flag[heap[0]] = _FROZEN
            n_heap -= 1
            heap[0] = heap[n_heap]
            sink(0, n_heap, key[n_heap])
    cost = np.full((h, w), np.inf)
    for i in range(h):
        for j in range(w):
            p = (i + _PAD) * width + j + _PAD
            if flag[p] == _FROZEN:
                cost[i, j] = value[p]
    return cost
