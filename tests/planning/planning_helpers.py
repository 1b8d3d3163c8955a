"""Test worlds built from numpy arrays, and a noise-free unicycle that drives the navigator on them."""

from __future__ import annotations

import math

import numpy as np

from symnav.mapping import Mapper, MapperConfig
from symnav.planning import Navigator
from symnav.sim import SimConfig, Simulator
from symnav.sim.actions import Action
from symnav.sim.collision import first_contact
from symnav.sim.motion import compose, relative
from symnav.world.scene import Scene

RES = 0.05


def rooms_scene(seed: int, rooms: tuple[int, int] = (2, 3), room_m: float = 3.5) -> Scene:
    """A ``rooms`` grid of square rooms, 0.1 m walls, one 0.8-1.0 m door in every inner wall of a spanning tree
    plus one extra, and a few furniture boxes; all from ``seed``."""
    rng = np.random.default_rng(seed)
    n = int(room_m / RES)
    rows, cols = rooms[0] * n + 2, rooms[1] * n + 2
    obstacle = np.zeros((rows, cols), bool)
    for r in range(rooms[0] + 1):
        obstacle[r * n : r * n + 2, :] = True
    for c in range(rooms[1] + 1):
        obstacle[:, c * n : c * n + 2] = True
    cells = [(r, c) for r in range(rooms[0]) for c in range(rooms[1])]
    joined, doors = {cells[0]}, []
    while len(joined) < len(cells):  # a random spanning tree of the rooms: every room reachable
        r, c = list(joined)[rng.integers(len(joined))]
        dr, dc = [(0, 1), (1, 0), (0, -1), (-1, 0)][rng.integers(4)]
        other = (r + dr, c + dc)
        if other in cells and other not in joined:
            joined.add(other)
            doors.append(((r, c), other))
    for (r, c), (r2, c2) in doors:
        width = int(rng.integers(16, 21))
        offset = int(rng.integers(8, n - width - 8))
        if r == r2:  # a door in the vertical wall between columns c and c2
            j = max(c, c2) * n
            obstacle[r * n + offset : r * n + offset + width, j : j + 2] = False
        else:
            i = max(r, r2) * n
            obstacle[i : i + 2, c * n + offset : c * n + offset + width] = False
    for _ in range(int(rng.integers(3, 7))):
        h, w = (int(v) for v in rng.integers(6, 20, size=2))
        i, j = int(rng.integers(4, rows - h - 4)), int(rng.integers(4, cols - w - 4))
        obstacle[i : i + h, j : j + w] = True
    return Scene(name=f"rooms-{seed}", source="test", obstacle=obstacle)


def cell_centre(cell: tuple[int, int]) -> tuple[float, float]:
    return (cell[1] + 0.5) * RES, (cell[0] + 0.5) * RES


def drive(
    navigator: Navigator, obstacle: np.ndarray, pose: np.ndarray, goal: tuple[int, int], max_steps: int
) -> tuple[np.ndarray, list, list]:
    """Run ``navigator`` toward ``goal`` on the exact unicycle (0.25 m steps that stop at the first contact of
    the 0.18 m disk, 10 degree turns) with the full map given, until it reports the goal reached.

    Returns the final pose, the actions and the statuses."""
    pose = np.asarray(pose, dtype=np.float64).copy()
    odometry = np.zeros(3)
    actions, statuses = [], []
    for _ in range(max_steps):
        action, status = navigator.act(obstacle, pose, goal, odometry)
        actions.append(action)
        statuses.append(status)
        if status.goal_reached:
            break
        if action == Action.FORWARD:
            dx, dy = 0.25 * math.cos(pose[2]), 0.25 * math.sin(pose[2])
            s = first_contact(obstacle, RES, pose[0], pose[1], dx, dy, 0.18)
            s = 1.0 if not math.isfinite(s) else max(s - 1e-6, 0.0)
            pose[:2] += (s * dx, s * dy)
            odometry = np.array([0.25 * s, 0.0, 0.0])
        else:
            turn = math.radians(10.0) * (1 if action == Action.TURN_LEFT else -1)
            pose[2] = (pose[2] + turn + math.pi) % (2 * math.pi) - math.pi
            odometry = np.array([0.0, 0.0, turn])
    return pose, actions, statuses


def stack_to_goal(scene: Scene, seed: int, max_steps: int) -> tuple[bool, float, int]:
    """The real stack (noise-free simulator, oracle-pose mapper, navigator) from a random start of ``scene`` to a
    random navigable goal cell: (reported reached, true distance to the goal at the end in metres, steps)."""
    rng = np.random.default_rng(seed)
    start = np.array(scene.sample_start(rng))
    goal_xy = np.array(scene.sample_start(rng)[:2])
    sim_cfg, map_cfg = SimConfig(noise=False), MapperConfig(pose_mode="oracle")
    sim, mapper, navigator = Simulator(scene, sim_cfg, seed), Mapper(map_cfg, sim_cfg.camera), Navigator()
    map_goal = compose(map_cfg.start_pose(), relative(start, np.array([*goal_xy, 0.0])))
    goal = (int(np.floor(map_goal[1] / RES)), int(np.floor(map_goal[0] / RES)))
    obs = sim.reset(start)
    mapper.reset(obs.depth)
    steps = 0
    for steps in range(1, max_steps + 1):  # noqa: B007 (the count is returned)
        action, status = navigator.act(mapper.maps[0], mapper.pose, goal, obs.odometry)
        if status.goal_reached:
            break
        before = sim.pose.copy()
        obs = sim.step(action)
        mapper.update(obs.depth, obs.odometry, relative(before, sim.pose))
    return status.goal_reached, float(np.hypot(*(sim.pose[:2] - goal_xy))), steps
