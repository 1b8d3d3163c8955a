"""Drive symnav's agent with a stream of depth frames and odometry, as a robot would, and write its map.

The "robot" here is symnav's simulator, used only as a source of frames: the loop sees nothing but what a real
robot gives (a depth image in metres and the odometry since the last frame) and returns only the action to
execute. Replace ``RobotStandIn`` with your robot's driver (docs/robot.md says the units and frames).

    python examples/robot_loop.py --steps 300 --out runs/robot-loop
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import symnav
from symnav.sim import SimConfig, Simulator
from symnav.world import episodes, load_scene


class RobotStandIn:
    """A depth camera on a wheeled base: ``reset`` gives the first frame, ``execute`` runs one action and returns
    the next frame and the odometry (forward m, left m, counter-clockwise rad) of the motion it sensed."""

    def __init__(self, scene: str, seed: int):
        episode = episodes(scene)[0]
        self.sim = Simulator(load_scene(episode.scene), SimConfig(), seed=seed)
        self.start = episode.start

    def reset(self) -> np.ndarray:
        return self.sim.reset(np.asarray(self.start)).depth

    def execute(self, action) -> tuple[np.ndarray, np.ndarray]:
        obs = self.sim.step(action)
        return obs.depth, obs.odometry


def main(argv: list[str] | None = None) -> float:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scene", default="procedural:small:3", help="the building the stand-in robot is in")
    parser.add_argument("--steps", type=int, default=1000, help="actions to take")
    parser.add_argument("--out", default="runs/robot-loop", help="folder for map.yaml + map.pgm")
    args = parser.parse_args(argv)

    robot = RobotStandIn(args.scene, seed=0)
    camera = SimConfig().camera  # the stand-in's camera: 128 x 128 pixels, 90 degrees, 1.25 m above the floor
    agent = symnav.ExplorationAgent(camera=dict(width=camera.width, height=camera.height,
                                                hfov_deg=camera.hfov_deg, height_m=camera.height_m))
    agent.reset()
    depth_m, odometry = robot.reset(), np.zeros(3)
    for _ in range(args.steps):
        step = agent.act(depth_m, odometry)  # map the frame, decide, plan, steer
        depth_m, odometry = robot.execute(step.action)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    agent.save_map(out / "map.yaml")
    x, y, theta = agent.pose
    print(f"{args.steps} steps with {agent.policy.name}: {agent.map.explored_m2:.2f} m2 marked explored on the "
          f"agent's map, pose estimate ({x:.2f} m, {y:.2f} m, {np.degrees(theta):.0f} deg) from the start "
          f"(wrote {out / 'map.yaml'} and map.pgm)")
    return agent.map.explored_m2


if __name__ == "__main__":
    main()
