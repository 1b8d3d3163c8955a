"""The simulator: true pose, discrete actions with LoCoBot noise, disk collisions, depth camera and the
ground-truth area seen (docs/design.md, "Simulator"; docs/architecture.md, "Simulator").

One :meth:`Simulator.step`: the commanded body-frame motion (forward 0.25 m or a 10 degree turn) is perturbed by
an actuation-noise sample; the agent translates along the straight segment of that displacement (in the frame of
its start pose) until its disk would first touch an obstacle cell, then turns by the full angle (a turn is never
blocked); the camera renders the new view and the seen grid takes its depth points. The odometry is the motion
actually achieved plus a sensor-noise sample, as ANS's noisy setting does.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from symnav.errors import SymnavError
from symnav.sim.actions import Action
from symnav.sim.camera import CameraConfig, DepthCamera
from symnav.sim.collision import clearance, first_contact
from symnav.sim.motion import compose
from symnav.sim.noise import MotionNoise, NoiseStream, measured_command
from symnav.sim.seen import mark_seen
from symnav.world.scene import Scene

#: How far short of the first contact a blocked move stops, so that round-off never leaves disk and cell
#: overlapping.
CONTACT_MARGIN_M = 1e-6


@dataclass(frozen=True)
class SimConfig:
    """Simulator settings (defaults: the paper's, i.e. ANS's noisy LoCoBot setting)."""

    forward_m: float = 0.25
    turn_deg: float = 10.0
    agent_radius_m: float = 0.18
    noise: bool = True  # LoCoBot actuation and odometry noise; False = exact motion and odometry
    noise_path: str | None = None  # None = the packaged symnav/data/locobot_noise.json
    camera: CameraConfig = field(default_factory=CameraConfig)
    vision_range_m: float = 3.25  # of the ground-truth seen grid

    def __post_init__(self) -> None:
        for name in ("forward_m", "turn_deg", "agent_radius_m", "vision_range_m"):
            if not getattr(self, name) > 0.0:
                raise SymnavError(f"sim config key '{name}' must be positive, got {getattr(self, name)!r}.")


@dataclass(frozen=True)
class Observation:
    """What the agent receives after a reset or a step (docs/architecture.md, "Simulator")."""

    depth: np.ndarray  # float32 (H, W) z-depth in metres, in (0, max_depth]
    odometry: np.ndarray  # float64 (3,) sensed body-frame motion (fwd, left, dtheta) of this step
    collided: bool  # the translation was blocked (the simulator's truth)


class Simulator:
    """One agent in one scene; ``pose`` is the true pose (x, y, theta), ``seen`` the ground-truth seen grid."""

    def __init__(self, scene: Scene, cfg: SimConfig | None = None, seed: int = 0):
        self.scene = scene
        self.cfg = cfg or SimConfig()
        self.rng = np.random.default_rng(seed)
        self.noise = NoiseStream(MotionNoise.load(self.cfg.noise_path), self.rng) if self.cfg.noise else None
        self.camera = DepthCamera(self.cfg.camera)
        turn = math.radians(self.cfg.turn_deg)
        self._commands = {
            Action.FORWARD: (self.cfg.forward_m, 0.0, 0.0),
            Action.TURN_LEFT: (0.0, 0.0, turn),
            Action.TURN_RIGHT: (0.0, 0.0, -turn),
        }
        self.pose = np.zeros(3)
        self.seen = np.zeros(scene.shape, dtype=bool)
        self._placed = False

    def reset(self, start_pose: np.ndarray) -> Observation:
        """Place the agent at ``start_pose`` (x, y, theta), clear the seen grid and observe."""
        pose = np.asarray(start_pose, dtype=np.float64).reshape(-1)
        if pose.shape != (3,) or not np.isfinite(pose).all():
            raise SymnavError(f"start pose {start_pose!r} must be three finite numbers (x, y, theta).")
        x, y = float(pose[0]), float(pose[1])
        name, r = self.scene.name, self.cfg.agent_radius_m
        if not self.scene.is_navigable(x, y):
            raise SymnavError(
                f"start pose ({x:.3f}, {y:.3f}) is off the navigable area of scene '{name}'; "
                "pick a start on scene.navigable (e.g. scene.sample_start)."
            )
        if clearance(self.scene.obstacle, self.scene.res, x, y, r) <= r:
            raise SymnavError(
                f"start pose ({x:.3f}, {y:.3f}) puts the agent's {r} m disk on an obstacle of scene '{name}'; "
                "pick a start farther from the walls."
            )
        self.pose = np.array([x, y, float(pose[2])])
        self.seen = np.zeros(self.scene.shape, dtype=bool)
        self._placed = True
        return Observation(self._observe(), np.zeros(3), False)

    def step(self, action: int) -> Observation:
        """Apply ``action`` (an :class:`Action`) with noise and collisions, then observe."""
        try:
            action = Action(action)
        except ValueError:
            raise SymnavError(
                f"action {action!r} is not a simulator action; use 0 (forward), 1 (turn left) or 2 (turn right)."
            ) from None
        if not self._placed:
            raise SymnavError("the simulator has no agent yet; call reset(start_pose) before step(action).")
        fwd, left, dtheta = self._commands[action]
        if self.noise is not None:  # the real motion departs from the command as it does from the measured one
            real, measured = self.noise.actuation(action), measured_command(action)
            fwd += real[0] - measured[0]
            left += real[1] - measured[1]
            dtheta += real[2] - measured[2]
        x, y, theta = self.pose.tolist()
        dx = fwd * math.cos(theta) - left * math.sin(theta)
        dy = fwd * math.sin(theta) + left * math.cos(theta)
        contact = first_contact(self.scene.obstacle, self.scene.res, x, y, dx, dy, self.cfg.agent_radius_m)
        collided = contact <= 1.0
        if collided:  # stop CONTACT_MARGIN_M short of the first contact along the move
            length = math.hypot(dx, dy)
            share = max(0.0, contact - CONTACT_MARGIN_M / length) if length > 0.0 else 0.0
            fwd, left = share * fwd, share * left
        achieved = np.array([fwd, left, dtheta])
        self.pose = compose(self.pose, achieved)
        odometry = achieved
        if self.noise is not None:
            e_fwd, e_left, e_theta = self.noise.sensor(action)
            odometry = np.array([fwd + e_fwd, left + e_left, dtheta + e_theta])
        return Observation(self._observe(), odometry, collided)

    def area_seen_m2(self) -> float:
        """The paper's metric: seen cells times the cell area."""
        return float(np.count_nonzero(self.seen)) * self.scene.res**2

    def _observe(self) -> np.ndarray:
        hits = self.camera.cast(self.scene.obstacle, self.scene.res, self.pose)
        mark_seen(self.seen, self.scene.res, self.pose, hits, self.camera, self.cfg.vision_range_m)
        return self.camera.shade(hits, self.rng)
