"""Simulator stage: actions, motion, LoCoBot noise, depth camera, collisions, ground-truth area seen
(docs/design.md, "Simulator"; interface in docs/architecture.md)."""

from symnav.sim.actions import Action
from symnav.sim.camera import CameraConfig, DepthCamera
from symnav.sim.noise import MotionNoise
from symnav.sim.simulator import Observation, SimConfig, Simulator

__all__ = ["Action", "CameraConfig", "DepthCamera", "MotionNoise", "Observation", "SimConfig", "Simulator"]
