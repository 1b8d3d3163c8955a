"""symnav's own older recording format: what an agent sensed, frame by frame, in one ``recording.npz``
(docs/robot.md, "Recordings"), read by ``symnav replay`` beside ROS 2 bags (:mod:`symnav.robot.bagreader`).

A recording holds N frames: ``depth_m`` float32 (N, H, W) metres (0, NaN or >= ``max_depth_m``: no reading),
``odometry`` float64 (N, 3) body-frame motion (forward, left, counter-clockwise turn) since the previous frame
(row 0: zeros), ``timestamps_s`` float64 (N,) strictly increasing, the camera's ``intrinsics`` (fx, fy, cx, cy)
in pixels with ``camera_height_m`` and ``max_depth_m``; optionally ``frame_index`` int (N,) = 0 .. N - 1 (a gap
is a lost frame), ``actions`` int8 (N,) the action taken after each frame (-1: none) and ``meta``, a JSON string
(the mapper settings under ``"mapper"``, where it came from under ``"source"``). :func:`load_recording` checks
all of it before anything is mapped, so a bad recording is refused whole.
"""

from __future__ import annotations

import json
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from symnav.errors import SymnavError
from symnav.io import atomic_write, ensure_writable_dir
from symnav.sim import CameraConfig

FORMAT = "symnav-recording/1"
FILE_NAME = "recording.npz"
REQUIRED = ("depth_m", "odometry", "timestamps_s", "intrinsics", "camera_height_m", "max_depth_m")


@dataclass(frozen=True)
class Recording:
    """One recorded stream (see the module docs for each array)."""

    depth_m: np.ndarray
    odometry: np.ndarray
    timestamps_s: np.ndarray
    camera: CameraConfig
    actions: np.ndarray
    meta: dict = field(default_factory=dict)

    @property
    def frames(self) -> int:
        return len(self.depth_m)

    def save(self, directory: str | Path) -> Path:
        """Write ``directory/recording.npz`` (compressed, atomically); returns its path."""
        path = ensure_writable_dir(directory) / FILE_NAME
        arrays = {
            "format": np.array(FORMAT),
            "depth_m": np.asarray(self.depth_m, dtype=np.float32),
            "odometry": np.asarray(self.odometry, dtype=np.float64),
            "timestamps_s": np.asarray(self.timestamps_s, dtype=np.float64),
            "frame_index": np.arange(self.frames, dtype=np.int64),
            "actions": np.asarray(self.actions, dtype=np.int8),
            "intrinsics": np.array(self.camera.intrinsics(), dtype=np.float64),
            "camera_height_m": np.array(self.camera.height_m, dtype=np.float64),
            "max_depth_m": np.array(self.camera.max_depth_m, dtype=np.float64),
            "meta": np.array(json.dumps(self.meta)),
        }

        def write(tmp: Path) -> None:
            with open(tmp, "wb") as f:
                np.savez_compressed(f, **arrays)

        return atomic_write(path, write)


def load_recording(directory: str | Path) -> Recording:
    """Read and check ``directory/recording.npz``: every array present with one row per frame, finite odometry,
    strictly increasing timestamps, no frame missing."""
    directory = Path(directory)
    path = directory / FILE_NAME
    if not path.is_file():
        raise SymnavError(
            f"recording folder '{directory}' has no {FILE_NAME}; record one into it with symnav explore or "
            f"write one as docs/robot.md describes."
        )
    try:
        with np.load(path, allow_pickle=False) as npz:
            data = {key: npz[key] for key in npz.files}
    except (OSError, ValueError, zipfile.BadZipFile) as exc:
        raise SymnavError(f"recording '{path}' cannot be read as a .npz file ({exc}); record it again.") from None
    missing = [key for key in REQUIRED if key not in data]
    if missing:
        raise SymnavError(f"recording '{path}' lacks {', '.join(missing)}; docs/robot.md lists the arrays it needs.")
    depth = data["depth_m"]
    if depth.ndim != 3 or depth.dtype.kind != "f" or len(depth) == 0:
        raise SymnavError(
            f"recording '{path}' has depth_m of shape {depth.shape} and dtype {depth.dtype}; it must be float "
            "metres of shape (frames, height, width) with at least one frame."
        )
    n = len(depth)
    odometry, times = data["odometry"], data["timestamps_s"]
    actions = data.get("actions", np.full(n, -1, dtype=np.int8))
    for name, array, shape in (("odometry", odometry, (n, 3)), ("timestamps_s", times, (n,)),
                               ("actions", actions, (n,)), ("frame_index", data.get("frame_index"), (n,))):
        if array is not None and array.shape != shape:
            raise SymnavError(
                f"recording '{path}' has {n} depth frames but {name} of shape {array.shape}, not {shape}: frames "
                "are missing; every frame needs its depth, odometry, timestamp and index."
            )
    if "frame_index" in data:
        _check_frame_index(path, data["frame_index"])
    if not np.isfinite(odometry).all():
        k = int(np.flatnonzero(~np.isfinite(odometry).all(axis=1))[0])
        raise SymnavError(
            f"recording '{path}' has odometry {odometry[k].tolist()} at frame {k}, which is not finite; every "
            "row must be three finite numbers (zeros where the odometry was lost)."
        )
    unsorted = np.flatnonzero(~(np.diff(times) > 0))  # NaN counts as out of order
    if unsorted.size or not np.isfinite(times).all():
        k = int(unsorted[0]) + 1 if unsorted.size else int(np.flatnonzero(~np.isfinite(times))[0])
        raise SymnavError(
            f"recording '{path}' has timestamps that do not strictly increase at frame {k} "
            f"({float(times[max(k - 1, 0)]):.6f} s, then {float(times[k]):.6f} s); sort the frames by time and drop "
            "duplicates."
        )
    intrinsics = np.asarray(data["intrinsics"], dtype=np.float64).reshape(-1)
    if intrinsics.shape != (4,) or not np.isfinite(intrinsics).all():
        raise SymnavError(
            f"recording '{path}' has intrinsics {intrinsics.tolist()}; they must be four finite numbers fx, fy, cx, "
            "cy in pixels."
        )
    fx, fy, cx, cy = intrinsics.tolist()
    camera = CameraConfig(
        height_m=float(data["camera_height_m"]), width=depth.shape[2], height=depth.shape[1],
        max_depth_m=float(data["max_depth_m"]), fx=fx, fy=fy, cx=cx, cy=cy,
    )
    meta = json.loads(str(data["meta"])) if "meta" in data else {}
    return Recording(depth, odometry.astype(np.float64), times.astype(np.float64), camera, actions.astype(np.int8),
                     meta)


def _check_frame_index(path: Path, index: np.ndarray) -> None:
    expected = np.arange(len(index))
    if not np.array_equal(index, expected):
        k = int(np.flatnonzero(index != expected)[0])
        before = int(index[k - 1]) if k else -1
        raise SymnavError(
            f"recording '{path}' jumps from frame {before} to frame {int(index[k])} at position {k}: frames are "
            "missing or out of order; record again, or renumber the frames you kept and fix their odometry."
        )
