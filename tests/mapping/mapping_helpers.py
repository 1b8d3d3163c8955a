"""Mapping test helpers: scenes built from numpy arrays, analytic depth, frame changes, a driven mapper."""

import numpy as np

from symnav.mapping import Mapper, MapperConfig
from symnav.mapping.bench import drive
from symnav.sim import SimConfig, Simulator
from symnav.sim.camera import CameraConfig
from symnav.sim.motion import compose, relative
from symnav.world.scene import Scene

CLEAN = SimConfig(noise=False)


def room_scene(seed: int = 0, width_m: float = 12.0, depth_m: float = 9.0) -> Scene:
    """Two rooms split by a wall with a 1.2 m door, 3-4 boxes placed from ``seed``; walls 0.1 m thick."""
    rng = np.random.default_rng(seed)
    rows, cols = int(depth_m / 0.05), int(width_m / 0.05)
    obstacle = np.zeros((rows, cols), bool)
    obstacle[:2], obstacle[-2:], obstacle[:, :2], obstacle[:, -2:] = True, True, True, True
    split = cols // 2 + int(rng.integers(-20, 21))
    door = int(rng.integers(20, rows - 44))
    obstacle[:, split : split + 2] = True
    obstacle[door : door + 24, split : split + 2] = False
    for _ in range(int(rng.integers(3, 5))):
        h, w = (int(v) for v in rng.integers(8, 24, size=2))
        i, j = int(rng.integers(10, rows - h - 10)), int(rng.integers(10, cols - w - 10))
        obstacle[i : i + h, j : j + w] = True
    return Scene(name=f"rooms-{seed}", source="test", obstacle=obstacle)


def to_map_frame(pose: np.ndarray, start: np.ndarray, map_start: np.ndarray) -> np.ndarray:
    """A scene-frame pose in the map frame, where the scene-frame ``start`` sits at ``map_start`` (and back, with
    the two start poses swapped)."""
    return compose(map_start, relative(start, pose))


def start_of(scene: Scene, seed: int) -> np.ndarray:
    """The episode start of ``scene`` drawn from ``seed``."""
    return np.array(scene.sample_start(np.random.default_rng(seed)))


def box_room(width_m: float = 5.0, depth_m: float = 4.0) -> Scene:
    """One walled room with a 0.6 m x 0.4 m box off its centre: walls are in view from everywhere."""
    rows, cols = int(depth_m / 0.05), int(width_m / 0.05)
    obstacle = np.zeros((rows, cols), bool)
    obstacle[:2], obstacle[-2:], obstacle[:, :2], obstacle[:, -2:] = True, True, True, True
    obstacle[rows // 4 : rows // 4 + 8, cols // 4 : cols // 4 + 12] = True
    return Scene(name="box-room", source="test", obstacle=obstacle)


def wall_depth(distance: float, camera: CameraConfig | None = None) -> np.ndarray:
    """Z-depth of a floor and an infinitely wide wall (0-2.5 m high) ``distance`` metres ahead."""
    camera = camera or CameraConfig()
    slopes = camera.row_slopes()[:, None] * np.ones((1, camera.width))
    with np.errstate(divide="ignore"):
        floor = np.where(slopes > 0, camera.height_m / slopes, np.inf)
    wall_visible = camera.height_m - slopes * distance <= 2.5
    depth = np.where(floor < distance, floor, np.where(wall_visible, distance, np.inf))
    return np.minimum(depth, camera.max_depth_m).astype(np.float32)


def run_mapper(seed: int, steps: int, mode: str, sim_cfg: SimConfig = CLEAN, **mapper_kw):
    """Drive ``room_scene(seed)`` for ``steps`` reactive steps; return the simulator, the mapper and the start."""
    scene = room_scene(seed)
    sim = Simulator(scene, sim_cfg, seed)
    mapper = Mapper(MapperConfig(pose_mode=mode, **mapper_kw), sim_cfg.camera)
    start = start_of(scene, seed)
    for k, (depth, odometry, true_delta) in enumerate(drive(sim, start, steps, seed)):
        if k == 0:
            mapper.reset(depth)
        else:
            mapper.update(depth, odometry, true_delta)
    return sim, mapper, start
