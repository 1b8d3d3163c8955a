"""ROS map_server maps as scenes: ``rosmap:PATH.yaml`` (docs/design.md, "World": unknown cells are not navigable).

A map is a YAML file (``image``, ``resolution`` m/pixel, ``origin`` [x, y, yaw] of the lower-left pixel,
``negate``, ``occupied_thresh``, ``free_thresh``, optional ``mode``) beside a PGM or PNG image. As map_server does
in trinary mode, a pixel's occupancy is ``p = (255 - v) / 255`` of its grey value ``v`` (``v / 255`` when
``negate`` is 1): occupied when ``p > occupied_thresh``, free when ``p < free_thresh``, unknown otherwise. Only
free pixels are free; occupied and unknown ones are solid. The image's row 0 is the top of the map (largest y),
so rows are flipped to make the row index grow with y, then resampled to 5 cm (:mod:`symnav.world.raster`).

:func:`save_rosmap` is the project's one writer of such maps (scenes, the agent's own map): a P5 PGM in
map_saver's trinary grey values (free 254, occupied 0, unknown 205) with ``negate: 0``, ``occupied_thresh:
0.65`` and ``free_thresh: 0.196``, which :func:`load_rosmap` reads back to the same free cells.
:func:`export_scene` writes any scene with it (``symnav data export-rosmap``).
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import imageio.v3 as iio
import numpy as np
import yaml

from symnav.errors import SymnavError
from symnav.io import atomic_write_bytes, ensure_writable_dir
from symnav.world.raster import resample_blocked
from symnav.world.scene import Scene

REQUIRED_KEYS = ("image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh")
_MODES = ("trinary", "scale")  # identical here: a binary map keeps only the free / not free split
GREY_FREE, GREY_OCCUPIED, GREY_UNKNOWN = 254, 0, 205  # map_saver's trinary values


def save_rosmap(
    directory: str | Path,
    free: np.ndarray,
    occupied: np.ndarray,
    resolution: float,
    origin: tuple[float, float] = (0.0, 0.0),
    name: str = "map",
) -> Path:
    """Write ``name.yaml`` + ``name.pgm`` in ``directory``; returns the YAML path.

    ``free`` and ``occupied`` are bool (H, W) grids whose row index grows with y (the scene and map frames); a
    cell that is neither is unknown. ``origin`` is the (x, y) metres of cell (0, 0)'s corner. Each file is
    written atomically, the image first, so a reader never finds a YAML without its image.
    """
    free, occupied = np.asarray(free, dtype=bool), np.asarray(occupied, dtype=bool)
    if free.ndim != 2 or free.shape != occupied.shape or free.size == 0:
        raise SymnavError(
            f"a ROS map needs free and occupied grids of one 2-D shape, got {free.shape} and {occupied.shape}."
        )
    if not resolution > 0:
        raise SymnavError(f"a ROS map needs a positive resolution in metres per pixel, got {resolution}.")
    grey = np.full(free.shape, GREY_UNKNOWN, dtype=np.uint8)
    grey[free] = GREY_FREE
    grey[occupied] = GREY_OCCUPIED
    h, w = grey.shape
    directory = ensure_writable_dir(directory)
    header = f"P5\n# symnav save_rosmap, {resolution:g} m/pixel\n{w} {h}\n255\n".encode()
    atomic_write_bytes(directory / f"{name}.pgm", header + np.ascontiguousarray(grey[::-1]).tobytes())
    meta = {
        "image": f"{name}.pgm",
        "mode": "trinary",
        "resolution": float(resolution),
        "origin": [float(origin[0]), float(origin[1]), 0.0],
        "negate": 0,
        "occupied_thresh": 0.65,
        "free_thresh": 0.196,
    }
    text = yaml.safe_dump(meta, sort_keys=False, default_flow_style=None)  # origin: [x, y, yaw], as map_saver
    return atomic_write_bytes(directory / f"{name}.yaml", text.encode())


def export_scene(scene: Scene, directory: str | Path, name: str = "map") -> Path:
    """Write ``scene`` as a ROS map with :func:`save_rosmap` (its free cells free, its obstacle cells occupied, at
    its resolution and origin); ``rosmap:`` reads it back to the same obstacle grid and navigable area."""
    return save_rosmap(directory, ~scene.obstacle, scene.obstacle, scene.res, scene.origin, name)


def read_pgm(path: Path) -> np.ndarray:
    """A PGM image (P2 plain or P5 raw, comments allowed, maxval up to 65535) as a 2-D array of grey values
    scaled to 0..255 (float64)."""
    data = path.read_bytes()
    magic = data[:2]
    if magic not in (b"P2", b"P5"):
        raise ValueError("not a P2 or P5 PGM file")
    header: list[int] = []
    pos = 2
    while len(header) < 3:  # width, height, maxval, each after whitespace and comments
        while pos < len(data) and (data[pos : pos + 1].isspace() or data[pos : pos + 1] == b"#"):
            if data[pos : pos + 1] == b"#":
                end = data.find(b"\n", pos)
                pos = len(data) if end < 0 else end
            pos += 1
        start = pos
        while pos < len(data) and data[pos : pos + 1].isdigit():
            pos += 1
        if start == pos:
            raise ValueError("truncated or malformed PGM header")
        header.append(int(data[start:pos]))
    width, height, maxval = header
    if not (width > 0 and height > 0 and 0 < maxval < 65536):
        raise ValueError(f"bad PGM size {width} x {height} or maxval {maxval}")
    if magic == b"P5":
        dtype = np.dtype(">u2") if maxval > 255 else np.dtype(np.uint8)
        raster = data[pos + 1 : pos + 1 + width * height * dtype.itemsize]
        if len(raster) < width * height * dtype.itemsize:
            raise ValueError("PGM raster is shorter than its header says")
        values = np.frombuffer(raster, dtype=dtype).astype(np.float64)
    else:
        text = b"\n".join(line.split(b"#", 1)[0] for line in data[pos:].splitlines())
        values = np.array(text.split(), dtype=np.float64)
        if values.size < width * height:
            raise ValueError("PGM raster is shorter than its header says")
        values = values[: width * height]
    return values.reshape(height, width) * (255.0 / maxval)


def _read_grey(path: Path) -> np.ndarray:
    """The image's grey values scaled to 0..255 (the mean of the colour channels, alpha ignored)."""
    with path.open("rb") as f:
        magic = f.read(2)
    if magic in (b"P2", b"P5"):
        return read_pgm(path)
    raw = np.asarray(iio.imread(path, plugin="pillow"))
    full = np.iinfo(raw.dtype).max if raw.dtype.kind in "ui" else 1.0
    image = raw.astype(np.float64) * (255.0 / full)
    if image.ndim == 3:
        colours = image.shape[2] - 1 if image.shape[2] in (2, 4) else image.shape[2]  # drop alpha
        image = image[..., :colours].mean(axis=2)
    if image.ndim != 2:
        raise ValueError(f"image has shape {raw.shape}")
    return image


def _number(meta: dict, key: str, yaml_path: Path, lo: float, hi: float) -> float:
    value = meta[key]
    if isinstance(value, bool) or not isinstance(value, int | float) or not lo <= value <= hi:
        raise SymnavError(f"ROS map '{yaml_path}' has {key}: {value!r}; it must be a number in [{lo}, {hi}].")
    return float(value)


def load_rosmap(yaml_path: str | Path) -> Scene:
    """The scene ``rosmap:<yaml_path>`` of a ROS map_server map; ``scene.origin`` is the map's origin (x, y)."""
    yaml_path = Path(yaml_path)
    try:
        meta = yaml.safe_load(yaml_path.read_text())
    except FileNotFoundError:
        raise SymnavError(f"ROS map '{yaml_path}' does not exist; pass the path of a map_server .yaml file.") from None
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
        reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise SymnavError(f"ROS map '{yaml_path}' is not valid YAML ({reason}); fix the file.") from None
    if not isinstance(meta, dict):
        raise SymnavError(f"ROS map '{yaml_path}' is not a YAML mapping of map_server keys; fix the file.")
    missing = [k for k in REQUIRED_KEYS if k not in meta]
    if missing:
        raise SymnavError(
            f"ROS map '{yaml_path}' lacks {', '.join(missing)}; add them (map_server needs {', '.join(REQUIRED_KEYS)})."
        )
    mode = meta.get("mode", "trinary")
    if mode not in _MODES:
        raise SymnavError(f"ROS map '{yaml_path}' has mode: {mode!r}; use mode trinary or scale.")
    resolution = _number(meta, "resolution", yaml_path, 1e-4, 10.0)
    occupied = _number(meta, "occupied_thresh", yaml_path, 0.0, 1.0)
    free = _number(meta, "free_thresh", yaml_path, 0.0, occupied)
    negate = meta["negate"]
    if negate not in (0, 1):
        raise SymnavError(f"ROS map '{yaml_path}' has negate: {negate!r}; use 0 or 1.")
    origin = meta["origin"]
    if not (isinstance(origin, list) and len(origin) == 3 and all(isinstance(v, int | float) for v in origin)):
        raise SymnavError(f"ROS map '{yaml_path}' has origin: {origin!r}; give [x, y, yaw] in metres and radians.")

    image_path = yaml_path.parent / str(meta["image"])
    try:
        grey = _read_grey(image_path)
    except FileNotFoundError:
        raise SymnavError(
            f"ROS map '{yaml_path}' names image '{image_path}', which does not exist; fix its image key."
        ) from None
    except Exception as exc:  # any decoder failure
        raise SymnavError(
            f"ROS map image '{image_path}' cannot be read ({exc}); give a PGM (P2/P5) or PNG image."
        ) from None
    occupancy = grey / 255.0 if negate else (255.0 - grey) / 255.0
    obstacle = resample_blocked(~(occupancy < free)[::-1], resolution)
    return Scene(
        name=f"rosmap:{yaml_path}",
        source="rosmap",
        obstacle=obstacle,
        origin=(float(origin[0]), float(origin[1])),
    )


def start_key(spec: str, scene: Scene) -> str:
    """What seeds the start of a ROS map's one episode: the map's grid and resolution, not its path, so that the
    episode does not depend on how the path is written (relative or absolute, with or without ``./``) or where
    the map lies."""
    grid = np.packbits(scene.obstacle, axis=None).tobytes()
    return f"rosmap:{scene.shape}:{scene.res}:{hashlib.sha256(grid).hexdigest()}"
