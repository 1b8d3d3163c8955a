"""World: scenes (procedural, Matterport3D, S3DIS, ROS maps), episodes and splits (docs/design.md, "World")."""

from symnav.world.gibson import DataStatus, FloorStatus, data_status, fetch, list_floors
from symnav.world.procedural import LARGE, PRESETS, SMALL, Layout, LayoutPreset, generate_layout, generate_scene
from symnav.world.rosmap import load_rosmap
from symnav.world.scene import AGENT_RADIUS_M, CELL_M, WALL_HEIGHT_M, Episode, Scene, navigable_mask
from symnav.world.specs import (
    SCENE_KINDS,
    SPLITS,
    SceneKind,
    episodes,
    load_scene,
    read_split,
    register_scene_kind,
    stable_seed,
)

__all__ = [
    "AGENT_RADIUS_M",
    "CELL_M",
    "LARGE",
    "PRESETS",
    "SCENE_KINDS",
    "SMALL",
    "SPLITS",
    "WALL_HEIGHT_M",
    "DataStatus",
    "Episode",
    "FloorStatus",
    "Layout",
    "LayoutPreset",
    "Scene",
    "SceneKind",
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
    "register_scene_kind",
    "stable_seed",
]
