"""ROS map_server maps: PGM P2/P5 and PNG, negate, thresholds, resampling to 5 cm, row flip, bad inputs; the
writer and the export of every scene kind."""

from pathlib import Path

import imageio.v3 as iio
import numpy as np
import pytest

from symnav.errors import SymnavError
from symnav.world import data_status, load_scene
from symnav.world.rosmap import export_scene, load_rosmap, read_pgm

FREE, OCCUPIED, UNKNOWN = 254, 0, 205


def write_pgm(path, grey, kind="P5", maxval=255):
    h, w = grey.shape
    header = f"{kind}\n# CREATOR: map_saver.cpp 0.050 m/pix\n{w} {h}\n# a comment between fields\n{maxval}\n"
    if kind == "P5":
        path.write_bytes(header.encode() + grey.astype(">u2" if maxval > 255 else np.uint8).tobytes())
    else:
        rows = "\n".join(" ".join(str(int(v)) for v in row) + " # row comment" for row in grey)
        path.write_text(header + rows + "\n")


def write_map(folder, grey, resolution=0.05, image="map.pgm", negate=0, kind="P5", extra=""):
    if image.endswith(".pgm"):
        write_pgm(folder / image, grey, kind)
    else:
        iio.imwrite(folder / image, grey.astype(np.uint8))
    yaml_path = folder / "map.yaml"
    yaml_path.write_text(
        f"image: {image}\nresolution: {resolution}\norigin: [-1.5, 2.0, 0.0]\nnegate: {negate}\n"
        f"occupied_thresh: 0.65\nfree_thresh: 0.196\n{extra}"
    )
    return yaml_path


def room(h=60, w=80, wall=1):
    """A free room with a ``wall``-pixel occupied border, an unknown band outside on the left."""
    grey = np.full((h, w), FREE, dtype=np.int64)
    grey[:wall], grey[-wall:], grey[:, :wall], grey[:, -wall:] = OCCUPIED, OCCUPIED, OCCUPIED, OCCUPIED
    return grey


def test_pgm_plain_and_raw_with_comments_read_the_same(tmp_path):
    grey = np.arange(12 * 7).reshape(12, 7) % 256
    write_pgm(tmp_path / "a.pgm", grey, "P2")
    write_pgm(tmp_path / "b.pgm", grey, "P5")
    write_pgm(tmp_path / "c.pgm", grey * 257, "P5", maxval=65535)
    for name in ("a.pgm", "b.pgm", "c.pgm"):
        assert np.allclose(read_pgm(tmp_path / name), grey)


@pytest.mark.parametrize("kind", ["P2", "P5"])
def test_same_scene_from_p2_p5_png_and_negated(tmp_path, kind):
    grey = room()
    scenes = []
    for sub, negate, image in ((kind, 0, "map.pgm"), ("png", 0, "map.png"), ("neg", 1, "map.pgm")):
        folder = tmp_path / sub
        folder.mkdir()
        scenes.append(load_rosmap(write_map(folder, 255 - grey if negate else grey, negate=negate, kind=kind,
                                            image=image)))
    assert all(np.array_equal(s.obstacle, scenes[0].obstacle) for s in scenes)
    assert scenes[0].shape == (60, 80) and scenes[0].origin == (-1.5, 2.0)
    assert scenes[0].obstacle[0].all() and not scenes[0].obstacle[1:-1, 1:-1].any()


def test_known_obstacle_lands_in_its_cell_and_rows_flip(tmp_path):
    # 2.5 cm source: pixel (top row r, column c) has its centre at x = (c + .5) 0.025, y = (H - 1 - r + .5) 0.025.
    h, w = 40, 48
    grey = np.full((h, w), FREE)
    r, c = 5, 30  # near the top of the image: high y
    grey[r, c] = OCCUPIED
    scene = load_rosmap(write_map(tmp_path, grey, resolution=0.025))
    assert scene.shape == (20, 24)
    x, y = (c + 0.5) * 0.025, (h - 1 - r + 0.5) * 0.025
    assert np.argwhere(scene.obstacle).tolist() == [list(scene.cell_of(x, y))] == [[17, 15]]


def test_coarser_source_is_upsampled_nearest_neighbour(tmp_path):
    grey = np.full((10, 10), FREE)
    grey[2, 7] = OCCUPIED  # 0.1 m pixels: rows 7 (from the bottom) -> cells 14, 15; column 7 -> 14, 15
    scene = load_rosmap(write_map(tmp_path, grey, resolution=0.1))
    assert scene.shape == (20, 20)
    assert sorted(map(tuple, np.argwhere(scene.obstacle).tolist())) == [(14, 14), (14, 15), (15, 14), (15, 15)]


def test_thin_wall_survives_downsampling_and_unknown_is_solid(tmp_path):
    grey = room(h=200, w=200)  # 2 cm pixels, 4 m x 4 m, ratio 2.5 to the 5 cm cells
    grey[:, 101] = OCCUPIED  # a 1-pixel (2 cm) wall splitting the room
    grey[:, 1:20] = UNKNOWN  # an unmapped strip
    scene = load_rosmap(write_map(tmp_path, grey, resolution=0.02))
    assert scene.shape == (80, 80)
    col = int(101.5 * 0.02 / 0.05)
    assert scene.obstacle[:, col].all() and not scene.obstacle[5:-5, col - 1].any()
    assert scene.obstacle[:, :8].all()  # unknown pixels 1..19 are cells 0..7
    right = scene.navigable[:, col + 1 :].any()
    left = scene.navigable[:, :col].any()
    assert left != right  # the thin wall separates the two halves


def test_between_thresholds_is_unknown_and_solid(tmp_path):
    grey = np.full((20, 20), FREE)
    grey[:, :10] = 150  # p = 0.41: between free_thresh and occupied_thresh
    scene = load_rosmap(write_map(tmp_path, grey))
    assert scene.obstacle[:, :10].all() and not scene.obstacle[:, 10:].any()


@pytest.mark.parametrize(
    ("content", "match"),
    [
        ("image: [unclosed\n", "not valid YAML"),
        ("- just\n- a list\n", "not a YAML mapping"),
        ("image: map.pgm\nresolution: 0.05\n", "lacks origin, negate, occupied_thresh, free_thresh"),
        ("image: map.pgm\nresolution: -1\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.2\n",
         "resolution"),
        ("image: map.pgm\nresolution: 0.05\norigin: [0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.2\n",
         "origin"),
        ("image: map.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 2\noccupied_thresh: 0.65\nfree_thresh: 0.2\n",
         "negate"),
        ("image: map.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.2\n"
         "mode: raw\n", "mode"),
        ("image: nothere.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\n"
         "free_thresh: 0.2\n", "does not exist"),
    ],
)
def test_bad_yaml_gives_one_sentence(tmp_path, content, match):
    write_pgm(tmp_path / "map.pgm", room())
    (tmp_path / "map.yaml").write_text(content)
    with pytest.raises(SymnavError, match=match) as err:
        load_rosmap(tmp_path / "map.yaml")
    assert str(err.value).count(". ") == 0 and str(err.value).endswith(".")


def test_missing_yaml_unreadable_image_and_no_free_space(tmp_path):
    with pytest.raises(SymnavError, match="does not exist; pass the path"):
        load_rosmap(tmp_path / "none.yaml")
    yaml_path = write_map(tmp_path, room())
    (tmp_path / "map.pgm").write_bytes(b"P5\n12 ")
    with pytest.raises(SymnavError, match="cannot be read"):
        load_rosmap(yaml_path)
    (tmp_path / "map.pgm").write_bytes(b"\x89PNG garbage")
    with pytest.raises(SymnavError, match="cannot be read"):
        load_rosmap(yaml_path)
    write_map(tmp_path, np.full((30, 30), OCCUPIED))
    with pytest.raises(SymnavError, match="no navigable area"):
        load_rosmap(yaml_path)


def test_save_rosmap_reads_back_to_the_same_free_cells(tmp_path):
    from symnav.world.rosmap import save_rosmap

    rng = np.random.default_rng(0)
    free = np.zeros((50, 70), dtype=bool)
    free[5:45, 5:65] = True
    occupied = np.zeros_like(free)
    occupied[4, 4:66] = occupied[45, 4:66] = True
    occupied[4:46, 4] = occupied[4:46, 65] = True
    occupied[20:22, 10:60] = rng.random((2, 50)) < 0.5  # speckle inside: occupied wins over free
    free &= ~occupied
    yaml_path = save_rosmap(tmp_path / "out", free, occupied, resolution=0.05, origin=(-1.5, 2.0))
    scene = load_rosmap(yaml_path)
    assert np.array_equal(~scene.obstacle, free)  # unknown and occupied both read back as solid
    assert scene.origin == (-1.5, 2.0)
    grey = read_pgm(yaml_path.parent / "map.pgm")
    assert grey[-1 - 20, 10:60].min() == 0 and grey[0, 0] == 205  # row 0 of the image is the top (largest y)


def test_save_rosmap_refuses_grids_of_different_shapes(tmp_path):
    from symnav.world.rosmap import save_rosmap

    with pytest.raises(SymnavError, match="one 2-D shape"):
        save_rosmap(tmp_path, np.zeros((3, 4), bool), np.zeros((4, 3), bool), 0.05)
    assert not any(tmp_path.iterdir())


REAL = pytest.mark.skipif(not any(f.cached for f in data_status().floors), reason="real floors not fetched")


@pytest.mark.parametrize(
    "spec", ["procedural:small:4", "procedural:large:2", pytest.param("mp3d:house12_floor_0", marks=REAL),
             pytest.param("s3dis:area2_floor_0", marks=REAL)]
)
def test_export_scene_reads_back_to_the_same_obstacles_navigable_area_and_origin(spec, tmp_path):
    scene = load_scene(spec)
    yaml_path = export_scene(scene, tmp_path / "map")
    back = load_scene(f"rosmap:{yaml_path}")
    assert np.array_equal(back.obstacle, scene.obstacle) and back.navigable_area_m2 == scene.navigable_area_m2
    assert back.origin == pytest.approx(scene.origin)
    again = load_rosmap(export_scene(back, tmp_path / "again"))  # a rosmap scene exports to itself
    assert np.array_equal(again.obstacle, scene.obstacle)


def test_the_shipped_example_map_is_the_export_of_procedural_small_4(tmp_path):
    example = Path(__file__).resolve().parents[2] / "examples" / "flat"
    export_scene(load_scene("procedural:small:4"), tmp_path)
    for name in ("map.yaml", "map.pgm"):
        assert (tmp_path / name).read_bytes() == (example / name).read_bytes()
    assert load_scene(f"rosmap:{example / 'map.yaml'}").navigable_area_m2 == pytest.approx(65.2, abs=0.05)
