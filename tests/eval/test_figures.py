"""Episode pictures: the agent's map carried into the ground truth's frame, the legend, and nothing cut off on
square, wide and tall maps (symnav.eval.figures)."""

import numpy as np
import pytest

from symnav.eval.figures import LEGEND, EpisodeFigure, Panel, map_grid_in_scene, map_to_scene

RES = 0.05


def test_a_map_point_ahead_of_the_start_lands_ahead_of_the_true_start_pose():
    start = np.array([2.0, 1.0, np.pi / 2])  # facing +y in the scene
    map_start = np.array([10.025, 10.025, 0.0])  # facing +x in the map
    ahead = map_start[:2] + [1.0, 0.0]  # 1 m ahead in the map frame
    assert map_to_scene(ahead[None], start, map_start)[0] == pytest.approx([2.0, 2.0])
    grid = np.zeros((401, 401), bool)
    grid[int(ahead[1] / RES), int(ahead[0] / RES)] = True
    box = (slice(0, 60), slice(0, 60))
    placed = map_grid_in_scene(grid, box, RES, start, map_start)
    rows, cols = np.nonzero(placed)
    assert placed.sum() >= 1 and np.all(np.abs(rows - 2.0 / RES) <= 1) and np.all(np.abs(cols - 2.0 / RES) <= 1)


@pytest.mark.parametrize("panels", [1, 2])  # replay's one map, explore's two
@pytest.mark.parametrize("shape", [(200, 200), (120, 480), (560, 190)])  # square, a wide floor, a tall map
def test_nothing_is_cut_off_and_the_end_of_the_path_is_marked(shape, panels):
    h, w = shape
    solid = np.zeros(shape, bool)
    solid[[0, -1]], solid[:, [0, -1]] = True, True
    seen = np.zeros(shape, bool)
    seen[: h // 2] = True
    path = np.array([[0.5, 0.5], [w * RES / 2, h * RES / 2], [w * RES - 0.5, h * RES - 0.5]])
    box = (slice(0, h), slice(0, w))
    names = ["ground truth", "agent's map, in the ground truth's frame (placed by the true start pose)"][:panels]
    figure = EpisodeFigure(names, box, RES)
    figure.show([Panel(name, solid, seen, path) for name in names], "a policy on rosmap:/a/long/path/map.yaml, "
                "seed 0: 12.3 m2 seen in 1000 steps")
    image = figure.rgb()
    assert image.shape[2] == 3 and image.std() > 0
    renderer = figure.canvas.get_renderer()
    width, height = figure.fig.bbox.width, figure.fig.bbox.height
    boxes = [artist.get_tightbbox(renderer) for artist in [*figure.axes, figure.title, *figure.fig.legends]]
    for k, box_px in enumerate(boxes):  # inside the figure, and apart from each other
        assert box_px.x0 >= -1 and box_px.y0 >= -1 and box_px.x1 <= width + 1 and box_px.y1 <= height + 1
        for other in boxes[k + 1 :]:
            assert not box_px.overlaps(other)
    for end, start in zip(figure.ends, figure.starts, strict=True):
        assert list(end.get_xydata()[0]) == list(path[-1]) and list(start.get_xydata()[0]) == list(path[0])
    if panels == 2:
        stacked = figure.axes[1].get_position().y1 <= figure.axes[0].get_position().y0
        assert stacked == (w / h > 2)  # a wide floor stacks its panels


def test_legend_names_free_obstacle_seen_path_start_and_end():
    labels = " | ".join(handle.get_label() for handle in LEGEND)
    for word in ("free", "obstacle", "seen free", "seen obstacle", "path", "start", "end"):
        assert word in labels
