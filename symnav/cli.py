"""The ``symnav`` command line: explore, data, bench (more subcommands join as their stages land).

Every bad input ends as one ``error: ...`` sentence on stderr and exit status 2, without a traceback.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from symnav.errors import SymnavError


def _start(text: str) -> tuple[float, float, float]:
    try:
        x, y, theta = (float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not X,Y,THETA (metres, metres, radians)") from None
    return x, y, theta


def _agent_config(args: argparse.Namespace):
    from symnav.config import load_config
    from symnav.env import AgentConfig

    overrides = list(args.set)
    if args.no_noise:
        overrides.append("sim.noise=false")
    if args.pose_mode:
        overrides.append(f"mapper.pose_mode={args.pose_mode}")
    return load_config(AgentConfig, args.config, overrides)


def cmd_explore(args: argparse.Namespace) -> int:
    from symnav.eval.explore import ExploreRequest, explore

    metrics = explore(
        ExploreRequest(
            scene=args.scene,
            policy=args.policy,
            steps=args.steps,
            seed=args.seed,
            out=Path(args.out),
            agent=_agent_config(args),
            checkpoint=args.checkpoint,
            start=args.start,
            episode=args.episode,
            video=args.video,
            record=Path(args.record) if args.record else None,
        )
    )
    print(f"{metrics['final_area_m2']:.2f} m2 seen by {args.policy} on {metrics['scene']} in {args.steps} steps "
          f"(wrote {args.out}/metrics.json, map.png{', episode.gif' if args.video else ''}"
          f"{f'; {args.record}/recording.npz' if args.record else ''})")
    return 0


def cmd_replay(args: argparse.Namespace) -> int:
    from symnav.eval.replay import replay

    result = replay(args.recording, args.out, pose_mode=args.pose_mode)
    print(f"{result['explored_m2']:.2f} m2 explored over {result['frames']} frames ({result['pose_mode']}; wrote "
          f"{args.out}/map.png, map.yaml, map.pgm, poses.csv, replay.json)")
    return 0


def cmd_train(args: argparse.Namespace) -> int:
    from symnav.config import load_config
    from symnav.policy.networks import net_config
    from symnav.rl.trainer import TrainSettings, train

    settings = load_config(TrainSettings, args.config, args.set)
    result = train(
        args.policy, args.scenes, args.steps, envs=args.envs, seed=args.seed, out=args.out,
        net=net_config(args.policy, args.preset) if args.preset else None,
        ppo=settings.ppo, env=settings.env, init=args.init, threads=args.threads,
    )
    _print_trained(args, result)
    return 0


def cmd_imitate(args: argparse.Namespace) -> int:
    from symnav.config import load_config
    from symnav.policy.networks import net_config
    from symnav.rl.trainer import TrainSettings, imitate

    settings = load_config(TrainSettings, args.config, args.set)
    result = imitate(
        args.policy, args.teacher, args.scenes, args.steps, envs=args.envs, seed=args.seed, out=args.out,
        net=net_config(args.policy, args.preset) if args.preset else None,
        imitation=settings.imitation, env=settings.env, threads=args.threads,
    )
    _print_trained(args, result)
    return 0


def _print_trained(args: argparse.Namespace, result) -> None:
    state = result.state
    area = f"; last mean episode area {state.curve[-1][1]:.1f} m2" if state.curve else ""
    print(f"trained {args.policy}: {state.steps} steps, {state.updates} updates in {state.wall_s:.0f} s{area} "
          f"(weights for --checkpoint in {result.out / 'policy'})")


def cmd_evaluate(args: argparse.Namespace) -> int:
    from symnav.eval.evaluate import EvalConfig, evaluate

    cfg = EvalConfig(policy=args.policy, scenes=args.scenes, seeds=args.seeds, steps=args.steps,
                     checkpoint=args.checkpoint, deterministic=args.deterministic, early=args.early_decisions,
                     agent=_agent_config(args))
    results = evaluate(cfg, args.out, workers=args.workers)
    summary = results["summary"]
    if not results["complete"]:
        raise SymnavError(
            f"{summary['failed']} of {summary['failed'] + summary['episodes']} episodes failed, so the evaluation "
            f"is incomplete (tracebacks in {args.out}/failed.jsonl; {args.out}/results.json covers the others); fix "
            f"the cause and run the same command again to retry them."
        )
    print(f"{args.policy} on {args.scenes}: {summary['mean']:.2f} +- {summary['std']:.2f} m2 at T={args.steps} "
          f"over {args.seeds} runs (wrote {args.out}/results.json)")
    return 0


def cmd_invariance(args: argparse.Namespace) -> int:
    from symnav.eval.invariance import run_invariance

    result = run_invariance(args.policy, args.states, args.out, rotations=args.rotations,
                            checkpoint=args.checkpoint, seed=args.seed)
    print(json.dumps({k: v for k, v in result.items() if not isinstance(v, list)}, indent=1))
    return 0


def cmd_data(args: argparse.Namespace) -> int:
    from symnav.world import SPLITS, gibson

    if args.data_command == "fetch":
        gibson.fetch()
    else:
        status = gibson.data_status()
        print(f"cache {status.cache}: {status.cached} of {len(status.floors)} real floors converted"
              + ("" if status.cached else " (run `symnav data fetch`)"))
        for floor in status.floors:
            print(floor)
        print("procedural:small:SEED, procedural:large:SEED and rosmap:PATH.yaml need no download; splits: "
              + ", ".join(SPLITS))
    return 0


def cmd_bench(args: argparse.Namespace) -> int:
    from symnav import bench

    figures = bench.run(nets=args.nets, train=args.train, steps=args.steps)
    print(json.dumps(figures, indent=1) if args.json else bench.format_table(figures))
    return 0


def cmd_reproduce(args: argparse.Namespace) -> int:
    from symnav.experiments.reproduce import reproduce

    report = reproduce(args.benchmark, args.out, args.set, workers=args.workers)
    print(f"wrote {report}, {Path(args.out) / 'results.json'} and {Path(args.out) / 'figures'}/")
    return 0


def _agent_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--no-noise", action="store_true", help="turn actuation and odometry noise off")
    p.add_argument("--pose-mode", choices=["oracle", "odometry", "scanmatch"])
    p.add_argument("--config", help="YAML file of agent settings (sim, mapper, planner)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="override one setting")


def _training_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--policy", required=True, help="ans, s-ans, e-ans, g-ans, fbe-rl or s-ans-fc")
    p.add_argument("--scenes", default="procedural-small/train")
    p.add_argument("--steps", type=int, required=True, help="low-level environment steps over all ranks")
    p.add_argument("--envs", type=int, default=4, help="subprocess environments per rank")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--preset", choices=["default", "paper"], help="network sizes (default: default)")
    p.add_argument("--threads", type=int, default=1, help="torch threads per rank")
    p.add_argument("--config", help="YAML file of training settings (ppo, imitation, env)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="override one setting")
    p.add_argument("--out", required=True)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="symnav", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("explore", help="run one episode and write metrics.json and map.png")
    p.add_argument("--scene", default="procedural:small:0", help="scene or split spec (see `symnav data list`)")
    p.add_argument("--policy", default="fbe", help="fbe, frontier, random or a learned policy name")
    p.add_argument("--checkpoint", help="folder with model.safetensors + config.json for a learned policy")
    p.add_argument("--steps", type=int, default=1000)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--episode", type=int, default=0, help="index of the episode when --scene is a split")
    p.add_argument("--start", type=_start, help="start pose X,Y,THETA in the scene frame (metres, radians)")
    _agent_options(p)
    p.add_argument("--video", action="store_true", help="also write episode.gif")
    p.add_argument("--record", metavar="DIR", help="also write what the agent sensed to DIR/recording.npz")
    p.add_argument("--out", default="runs/explore")
    p.set_defaults(run=cmd_explore)

    p = sub.add_parser("replay", help="map a recording (symnav explore --record) without the simulator")
    p.add_argument("recording", help="folder with recording.npz (format in docs/robot.md)")
    p.add_argument("--pose-mode", choices=["odometry", "scanmatch"], help="default: the recording's")
    p.add_argument("--out", required=True)
    p.set_defaults(run=cmd_replay)

    p = sub.add_parser("train", help="train a global-policy network with PPO (also under torchrun)")
    _training_options(p)
    p.add_argument("--init", help="start from this exported policy/ folder (same network), e.g. after imitate")
    p.set_defaults(run=cmd_train)

    p = sub.add_parser("imitate", help="train a global-policy network by DAgger on a teacher's labels")
    _training_options(p)
    p.add_argument("--teacher", required=True, help="frontier or oracle (privileged: sees the true floor)")
    p.set_defaults(run=cmd_imitate)

    p = sub.add_parser("evaluate", help="every episode of a split once per seed; results.json")
    p.add_argument("--policy", required=True)
    p.add_argument("--checkpoint")
    p.add_argument("--scenes", required=True)
    p.add_argument("--seeds", type=int, default=5)
    p.add_argument("--steps", type=int, default=1000)
    p.add_argument("--deterministic", action="store_true", help="take the most likely goal instead of sampling")
    p.add_argument("--early-decisions", action="store_true",
                   help="decide again as soon as the goal is reached, blocked or unreachable (oracle, frontier-labels)")
    p.add_argument("--workers", type=int, help="parallel worker processes (default: one per core)")
    _agent_options(p)
    p.add_argument("--out", required=True)
    p.set_defaults(run=cmd_evaluate)

    p = sub.add_parser("invariance", help="the critic's rotation spread and feature similarity (paper's appendix)")
    p.add_argument("--policy", required=True)
    p.add_argument("--checkpoint")
    p.add_argument("--states", required=True, help="safetensors file with key 'states' (N, 8, G, G)")
    p.add_argument("--rotations", type=int, default=24)
    p.add_argument("--seed", type=int, default=0, help="initialisation seed when no --checkpoint is given")
    p.add_argument("--out", required=True)
    p.set_defaults(run=cmd_invariance)

    p = sub.add_parser("reproduce", help="the paper's experiments from a benchmark file, ending in report.html")
    p.add_argument("benchmark", help="benchmark YAML file, e.g. benchmarks/paper.yaml")
    p.add_argument("--out", default="results/paper", help="output folder (re-run the same command to resume)")
    p.add_argument("--workers", type=int, help="parallel evaluation workers (default: one per CPU core)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="override one setting")
    p.set_defaults(run=cmd_reproduce)

    p = sub.add_parser("data", help="fetch or list the real floor maps (Matterport3D, S3DIS)")
    p.add_argument("data_command", choices=["fetch", "list"])
    p.set_defaults(run=cmd_data)

    p = sub.add_parser("bench", help="measure the speed of the loop, the networks and training")
    p.add_argument("--json", action="store_true")
    p.add_argument("--nets", action="store_true", help="also time every network and preset")
    p.add_argument("--train", action="store_true", help="also measure PPO training throughput")
    p.add_argument("--steps", type=int, default=1000, help="low-level steps per loop measurement")
    p.set_defaults(run=cmd_bench)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.run(args)
    except SymnavError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # output piped into a reader that stopped (e.g. `| head`)
        return 0
    except KeyboardInterrupt:
        print("error: interrupted; nothing was written for the unfinished run.", file=sys.stderr)
        return 130


if __name__ == "__main__":
    raise SystemExit(main())
