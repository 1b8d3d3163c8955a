"""World: scenes (procedural, Matterport3D, S3DIS, ROS maps), episodes and splits (docs/design.md, "World")."""

from symnav.world.gibson import DataStatus, FloorStatus, data_status, fetch, list_floors
from symnav.world.procedural import LARGE, PRESETS, SMALL, Layout, LayoutPreset, generate_layout, generate_scene
from symnav.world.rosmap import load_rosmap
from symnav.world.scene import AGENT_RADIUS_M, CELL_M, WALL_HEIGHT_M, Episode, Scene, navigable_mask
from symnav.world.specs import SPLITS, episodes, load_scene, read_split, stable_seed

__all__ = [
    "AGENT_RADIUS_M",
    "CELL_M",
    "LARGE",
    "PRESETS",
    "SMALL",
    "SPLITS",
    "WALL_HEIGHT_M",
    "DataStatus",
    "Episode",
    "FloorStatus",
    "Layout",
    "LayoutPreset",
    "Scene",
    "data_status",
    "episodes",
    "fetch",
    "generate_layout",
    "generate_scene",
    "list_floors",
    "load_rosmap",
    "load_scene",
    "navigable_mask",
    "read_split",
    "stable_seed",
]
