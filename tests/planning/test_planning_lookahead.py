"""The short-term goal's shortcut (symnav.planning.lookahead): a unique least circle value is taken without a sort,
and the result is the rule's, on random fields and on symmetric ones whose circle values tie."""

import numpy as np
import pytest

from symnav.planning import PlannerConfig, Window, build_costmap, distance_field
from symnav.planning.lookahead import _aim

CFG = PlannerConfig()
R_CAP = CFG.inflation_radius_cells + 1e-6  # the clearance a segment keeps at most (as short_term_goal_point)


@pytest.mark.parametrize("seed", range(6))
def test_the_short_term_goal_is_the_sorted_rules_own(seed):
    rng = np.random.default_rng(seed)
    size = 80
    obstacle = rng.random((size, size)) < [0.0, 0.01, 0.03][seed % 3]  # 0: open, symmetric fields, tied values
    window = Window.whole(obstacle.shape)
    costmap = build_costmap(obstacle, window, CFG)
    free = np.argwhere(costmap.classes == 0)
    radius = CFG.short_term_goal_m / CFG.res
    checked = 0
    for _ in range(60):
        source, start = (tuple(int(v) for v in free[rng.integers(len(free))]) for _ in range(2))
        field = distance_field(costmap, source)
        if not np.isfinite(field.at(start)):
            continue
        path = field.path_from(start)
        along = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(path, axis=0).T))])
        keep = np.minimum(np.minimum.accumulate(costmap.clearance[path[:, 0], path[:, 1]]), R_CAP)
        reach = int(np.searchsorted(along, 1.5 * radius, side="right"))
        args = (field.cost, costmap.clearance, 0, 0)
        # at cell centres (ties on symmetric fields) and off them
        y, x = (start[0] + 0.5, start[1] + 0.5) if checked % 2 else tuple(np.array(start) + rng.uniform(0, 1, 2))
        rest = (y, x, radius, path[:reach], along[:reach], keep[:reach])
        assert _aim(*args, *rest) == _aim(*args, *rest, False)
        checked += 1
    assert checked > 20



def test_tied_least_values_keep_the_sorts_order():
    """On a plateau every circle value ties; the sort, not the first least value, decides (as before)."""
    cost, clearance = np.full((40, 40), 5.0), np.full((40, 40), 10.0)
    path, along, keep = np.array([[20, 20], [20, 21]]), np.array([0.0, 1.0]), np.array([5.0, 5.0])
    args = (cost, clearance, 0, 0, 20.5, 20.5, 10.0, path, along, keep)
    assert _aim(*args) == _aim(*args, False)
