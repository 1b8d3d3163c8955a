"""The exploration agent on a sensor stream: depth frames and odometry in, one action out (docs/robot.md).

:class:`ExplorationAgent` is the whole agent stack of the paper (Sec. 3.1): the mapper with its pose estimate,
the global policy, the planner and the local controller, fed by what a robot senses. It knows nothing of the
simulator: ``symnav explore`` drives the very same object with the simulator's frames
(:class:`symnav.env.Explorer`), and a robot or another simulator drives it with its own.

Each :meth:`ExplorationAgent.act` is one low-level step, in the order of the episode loop: map the frame (the
first frame after :meth:`~ExplorationAgent.reset` starts the map), let the global policy decide (every
``decision_period`` steps) or re-target, then plan and steer toward the goal. Frames: the agent's start pose is
the origin, heading along +x, +y to its left (docs/architecture.md, "Frames and units"); the map frame of
:class:`~symnav.mapping.Mapper` is that frame shifted to the map's centre cell.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numba import njit

from symnav.config import from_dict
from symnav.errors import SymnavError
from symnav.mapping import Mapper, MapperConfig
from symnav.planning import Navigator, NavStatus, PlannerConfig
from symnav.policy import DEFAULT_POLICY, DecisionContext, GlobalPolicy, make_policy
from symnav.policy.base import Cell
from symnav.robot.bagwriter import BagRecorder
from symnav.sim import Action, CameraConfig, SimConfig
from symnav.sim.motion import relative
from symnav.task import task_field, task_value
from symnav.world.rosmap import save_rosmap

PUBLIC_POSE_MODES = ("scanmatch", "odometry")  # "oracle" needs the simulator's true motion


@dataclass
class AgentConfig:
    """Everything below the global policy: simulator (its camera is the agent's), mapper and planner settings."""

    sim: SimConfig = field(default_factory=SimConfig)
    mapper: MapperConfig = field(default_factory=MapperConfig)
    planner: PlannerConfig = field(default_factory=PlannerConfig)
    local_size: int = task_field("window")  # G, the task's window by default (symnav.task)


@dataclass(frozen=True)
class AgentStep:
    """What one :meth:`ExplorationAgent.act` returns."""

    action: Action  # the next low-level action (forward 0.25 m, turn left / right 10 degrees)
    goal_m: np.ndarray  # (x, y) of the long-term goal in metres, start-pose frame
    goal_cell: Cell  # the same goal as a map cell (i, j)
    status: NavStatus  # the navigator's view of that goal (reached, unreachable, ...)


@dataclass(frozen=True)
class AgentMap:
    """The agent's map: bool (M, M) grids whose cell (i, j) covers x in ``origin_m[0] + [j, j + 1) res``, y in
    ``origin_m[1] + [i, i + 1) res`` of the start-pose frame (row index grows with y)."""

    obstacle: np.ndarray
    explored: np.ndarray
    resolution_m: float
    origin_m: tuple[float, float]

    @property
    def explored_m2(self) -> float:
        return float(np.count_nonzero(self.explored)) * self.resolution_m**2


class GoalSchedule:
    """The global policy's timing (paper Sec. 3.2): it decides at every ``decision_period``-th step and may
    re-target at the steps in between (``decision_period``: the task's by default); ``goals`` lists (step, goal
    cell) at each change of goal."""

    def __init__(self, policy: GlobalPolicy, rng: np.random.Generator, decision_period: int | None = None):
        decision_period = task_value("decision_period", decision_period)
        if decision_period < 1:
            raise SymnavError(f"decision_period {decision_period} must be a positive number of steps (paper: 25).")
        self.policy = policy
        self.period = decision_period
        policy.reset(rng)
        self.steps = 0
        self.goal: Cell | None = None
        self.goals: list[tuple[int, Cell]] = []

    @property
    def deciding(self) -> bool:
        """Whether the next step is a decision."""
        return self.steps % self.period == 0

    def next_goal(self, ctx: DecisionContext, status: NavStatus, decided: Cell | None = None) -> Cell:
        """The goal of this step: a new decision (``decided``, where the policy's decision was taken outside, e.g.
        together with other episodes'), a re-target, or the current goal."""
        if self.deciding:
            new_goal = self.policy.decide(ctx) if decided is None else decided
        else:
            new_goal = self.policy.retarget(ctx, status)
        if new_goal is not None and new_goal != self.goal:
            self.goal = new_goal
            self.goals.append((self.steps, new_goal))
        self.steps += 1
        return self.goal


class ExplorationAgent:
    """Mapper + pose estimate + global policy + planner + local controller of one robot (docs/robot.md).

    ``camera`` is a :class:`~symnav.sim.CameraConfig` or a dict of its fields (width, height, hfov_deg,
    height_m, max_depth_m, or a calibration fx, fy, cx, cy); ``policy`` a policy name (``symnav explore
    --policy``; the learned ones load ``checkpoint`` or the shipped weights; by default
    :data:`symnav.policy.DEFAULT_POLICY`, the one ``symnav explore`` runs) or a :class:`~symnav.policy.GlobalPolicy`;
    ``seed`` seeds the policy's sampling. The other settings default to
    those of ``symnav explore``.
    """

    def __init__(
        self,
        policy: str | GlobalPolicy = DEFAULT_POLICY,
        camera: CameraConfig | dict | None = None,
        *,
        robot_radius_m: float = 0.18,
        map_size: int = 961,
        resolution_m: float = 0.05,
        pose_mode: str = "scanmatch",
        checkpoint: str | Path | None = None,
        seed: int = 0,
        decision_period: int | None = None,
        recorder: BagRecorder | None = None,
    ):
        if pose_mode not in PUBLIC_POSE_MODES:
            raise SymnavError(
                f"pose_mode '{pose_mode}' is not available on a sensor stream; use 'scanmatch' (odometry corrected "
                "by scan matching) or 'odometry' (trust the odometry as it is)."
            )
        if camera is None:
            camera = CameraConfig()
        elif isinstance(camera, dict):
            camera = from_dict(CameraConfig, camera, "camera")
        elif not isinstance(camera, CameraConfig):
            raise SymnavError(f"camera {camera!r} must be a CameraConfig or a dict of its fields (width, fx, ...).")
        cfg = AgentConfig(
            sim=SimConfig(camera=camera, agent_radius_m=robot_radius_m),
            mapper=MapperConfig(map_size=map_size, res=resolution_m, pose_mode=pose_mode),
            planner=PlannerConfig(res=resolution_m, agent_radius_m=robot_radius_m),
        )
        if isinstance(policy, str):
            policy = make_policy(policy, checkpoint=None if checkpoint is None else str(checkpoint))
        self._build(cfg, policy, seed, decision_period, recorder)

    @classmethod
    def from_config(
        cls, cfg: AgentConfig, policy: GlobalPolicy | None = None, seed: int = 0, decision_period: int | None = None,
        recorder: BagRecorder | None = None,
    ) -> ExplorationAgent:
        """The agent of a typed :class:`AgentConfig` (any pose mode). Without a policy, :meth:`act` is refused
        and the caller picks each goal (:meth:`navigate`), as the gymnasium environment's policy does. A
        ``recorder`` streams every frame, odometry and action of the episode into a ROS 2 bag (``symnav explore
        --record``)."""
        agent = cls.__new__(cls)
        agent._build(cfg, policy, seed, decision_period, recorder)
        return agent

    def _build(
        self, cfg: AgentConfig, policy: GlobalPolicy | None, seed: int, decision_period: int | None,
        recorder: BagRecorder | None = None,
    ) -> None:
        self.cfg = cfg
        self.recorder = recorder
        self.camera = cfg.sim.camera
        self.policy = policy
        self.decision_period = task_value("decision_period", decision_period)
        self.mapper = Mapper(cfg.mapper, self.camera)
        self.navigator = Navigator(cfg.planner)
        self.schedule: GoalSchedule | None = None
        self._rng = np.random.default_rng(seed)
        self._start = cfg.mapper.start_pose()
        self._shape = (int(self.camera.height), int(self.camera.width))
        self._started = False
        self._reset_called = False
        self.steps = 0
        self.status = NavStatus()
        self._odometry = np.zeros(3)
        self.seconds = {"map": 0.0, "decide": 0.0, "plan": 0.0}

    def reset(self) -> None:
        """Start a new episode: the next frame is the first of an empty map, taken at the start pose."""
        self.navigator.reset()
        if self.policy is not None:
            self.schedule = GoalSchedule(self.policy, self._rng, self.decision_period)
        self._started = False
        self._reset_called = True
        self.steps = 0
        self.status = NavStatus()
        self._odometry = np.zeros(3)
        if self.recorder is not None:
            self.recorder.reset()

    def act(self, depth_m: np.ndarray, odometry) -> AgentStep:
        """One step: map ``depth_m`` (H, W metres; 0 or NaN = no reading) after the body-frame motion
        ``odometry`` = (forward, left, counter-clockwise turn) since the last call, then choose the action."""
        if self.policy is None:
            raise SymnavError(
                "this agent has no global policy (it was built to take goals from outside); build it with "
                "ExplorationAgent(policy=...) to call act, or pick goals with navigate."
            )
        self.observe(depth_m, odometry)
        t0 = time.perf_counter()
        goal = self.schedule.next_goal(self.context(), self.status)
        self.seconds["decide"] += time.perf_counter() - t0
        action = self.navigate(goal)
        return AgentStep(action, self.goal_m(goal), goal, self.status)

    def observe(self, depth_m: np.ndarray, odometry, true_delta: np.ndarray | None = None) -> None:
        """Map one frame: the first after :meth:`reset` starts the map (its odometry is ignored); each later one
        first moves the pose estimate by ``odometry`` (``true_delta``: the true motion, for pose mode oracle)."""
        if not self._reset_called:
            raise SymnavError("the agent has not started an episode; call agent.reset() before the first frame.")
        depth = self._check_depth(depth_m)
        odometry = _check_odometry(odometry)
        t0 = time.perf_counter()
        if not self._started:
            self.mapper.reset(depth)
            self._started = True
            odometry = np.zeros(3)
        else:
            self.mapper.update(depth, odometry, true_delta)
            self.steps += 1
        self._odometry = odometry
        self.seconds["map"] += time.perf_counter() - t0
        if self.recorder is not None:
            self.recorder.add_frame(depth, odometry)

    def navigate(self, goal_cell: Cell) -> Action:
        """The action toward ``goal_cell`` (map cell) from the current estimate; updates :attr:`status`."""
        if not self._started:
            raise SymnavError("the agent has no map yet; pass it the first frame (observe or act) before navigating.")
        t0 = time.perf_counter()
        action, self.status = self.navigator.act(self.mapper.maps[0], self.mapper.pose, goal_cell, self._odometry)
        self.seconds["plan"] += time.perf_counter() - t0
        if self.recorder is not None:
            self.recorder.add_action(action)
        return action

    def context(self) -> DecisionContext:
        """What a global policy sees now (its 8 x G x G state is built only if asked for)."""
        return DecisionContext(
            maps=self.mapper.maps, pose=self.mapper.pose, agent_cell=self.mapper.agent_cell,
            local_size=self.cfg.local_size, explored_box=self.mapper.explored_box,
        )

    @property
    def pose(self) -> np.ndarray:
        """The pose estimate (x, y, theta) in the start-pose frame: metres, radians counter-clockwise."""
        return relative(self._start, self.mapper.pose)

    @property
    def odometry(self) -> np.ndarray:
        """The body-frame motion (forward, left, counter-clockwise turn) of the last frame (zeros at the first)."""
        return self._odometry.copy()

    @property
    def goals(self) -> list[tuple[int, Cell]]:
        """(step, goal cell) at each change of the long-term goal in this episode."""
        return [] if self.schedule is None else list(self.schedule.goals)

    def goal_m(self, goal_cell: Cell) -> np.ndarray:
        """The centre of map cell ``goal_cell`` as (x, y) metres in the start-pose frame."""
        res = self.cfg.mapper.res
        return np.array([(goal_cell[1] + 0.5) * res, (goal_cell[0] + 0.5) * res]) - self._start[:2]

    @property
    def map(self) -> AgentMap:
        """The obstacle and explored maps (copies) with their placement in the start-pose frame."""
        maps = self.mapper.maps
        res = self.cfg.mapper.res
        origin = (-float(self._start[0]), -float(self._start[1]))
        return AgentMap(maps[0] > 0.5, maps[1] > 0.5, res, origin)

    def save_map(self, path: str | Path) -> Path:
        """Write the map as a ROS ``map_server`` map, ``path`` (``NAME.yaml``) beside ``NAME.pgm``; the start pose
        is the map's origin (0, 0). Explored cells without an obstacle are free, the rest unknown."""
        path = Path(path)
        if path.suffix != ".yaml":
            raise SymnavError(f"map path '{path}' must name the YAML file of the ROS map, e.g. 'map.yaml'.")
        m = self.map
        return save_rosmap(path.parent, m.explored & ~m.obstacle, m.obstacle, m.resolution_m, m.origin_m, path.stem)

    def _check_depth(self, depth_m) -> np.ndarray:
        """``depth_m`` as a float array of the camera's shape, refusing what cannot be metres of this camera."""
        depth = np.asarray(depth_m)
        if depth.shape != self._shape:
            h, w = self._shape
            raise SymnavError(
                f"depth frame has shape {depth.shape} but the camera is {w} x {h} pixels, frames of ({h}, {w}) "
                "rows and columns; pass the camera's full frame or set the camera's width and height."
            )
        if depth.dtype.kind != "f":
            raise SymnavError(
                f"depth frame has dtype {depth.dtype}; pass float metres (a 16-bit frame in millimetres: "
                "depth.astype(np.float32) / 1000)."
            )
        if depth.dtype not in (np.float32, np.float64):  # e.g. float16, which the compiled kernels do not take
            depth = depth.astype(np.float32)
        negative, in_range, beyond = _count_readings(depth, float(self.camera.max_depth_m))
        if negative:
            raise SymnavError(
                f"depth frame has {negative} negative readings; pass metres with 0 or NaN where there is no reading."
            )
        if beyond and not in_range:
            raise SymnavError(
                f"depth frame has no reading within the camera's max_depth_m = {self.camera.max_depth_m:g} m (its "
                f"readings reach {np.nanmax(depth[np.isfinite(depth)]):g}), as if millimetres were passed as "
                "metres; divide millimetres by 1000, or raise camera max_depth_m."
            )
        return depth


def _check_odometry(odometry) -> np.ndarray:
    """``odometry`` as float64 (forward, left, turn), refusing anything but three finite numbers."""
    try:
        values = np.asarray(odometry, dtype=np.float64)
    except (TypeError, ValueError):
        values = None
    if values is None or values.shape != (3,) or not all(map(math.isfinite, values.tolist())):
        raise SymnavError(
            f"odometry {odometry if values is None else values.tolist()!r} must be three finite numbers (forward m, "
            "left m, counter-clockwise turn rad) since the last frame; pass zeros for a frame without odometry."
        )
    return values


@njit(cache=True, nogil=True)
def _count_readings(depth, max_depth):
    """How many pixels of ``depth`` are negative, in (0, max_depth) and finite at or beyond ``max_depth`` (summed
    without branches, which the compiler vectorises)."""
    negative, in_range, beyond = 0, 0, 0
    flat = depth.ravel()
    for k in range(flat.size):
        d = flat[k]
        negative += np.int32(d < 0.0)
        in_range += np.int32(d > 0.0) & np.int32(d < max_depth)
        beyond += np.int32(d >= max_depth) & np.int32(d < np.inf)
    return negative, in_range, beyond
