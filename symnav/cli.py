"""The symnav command line: explore, train, evaluate and analyse exploration policies (S-ANS, CVPR 2022).

Every bad input ends as one ``error: ...`` sentence on stderr and exit status 2, without a traceback; the library
names its inputs, and this layer names the options that set them. A subcommand joins with one parser function
(listed in ``SUBCOMMANDS``) and one ``cmd_*`` function.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
import textwrap
from pathlib import Path

from symnav.errors import SymnavError, did_you_mean
from symnav.io import FolderHeld
from symnav.policy import DEFAULT_POLICY, LEARNED, POLICIES
from symnav.policy.teachers import TEACHERS
from symnav.task import task_value

DEFAULT_OUT = Path("runs/explore")


def _start(text: str) -> tuple[float, float, float]:
    try:
        x, y, theta = (float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not X,Y,THETA (metres, metres, radians)") from None
    return x, y, theta


def _count(least: int):
    """An argparse type: a whole number >= ``least``."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            value = None
        if value is None or value < least:
            raise argparse.ArgumentTypeError(f"'{text}' is not a whole number >= {least}")
        return value

    return parse


def _fresh_run_dir(base: Path = DEFAULT_OUT) -> Path:
    """``base`` if it does not exist yet, else the first of ``base-2``, ``base-3``, ... that does not: ``explore``
    without ``--out`` never overwrites an earlier run."""
    candidate, n = base, 1
    while candidate.exists():
        n += 1
        candidate = base.with_name(f"{base.name}-{n}")
    return candidate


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

    out = _fresh_run_dir() if args.out is None else Path(args.out)
    metrics = explore(
        ExploreRequest(
            scene=args.scene,
            policy=args.policy,
            steps=args.steps,
            seed=args.seed,
            out=out,
            agent=_agent_config(args),
            checkpoint=args.checkpoint,
            options=_policy_settings(args),
            start=args.start,
            episode=args.episode,
            video=args.video,
            progress=sys.stderr if sys.stderr.isatty() else None,
            record=Path(args.record) if args.record else None,
            force=args.force,
        )
    )
    print(f"{args.policy} on {metrics['scene']}, {args.steps} steps: {metrics['final_area_m2']:.2f} m2 seen by the "
          f"camera (the paper's area seen), {metrics['map_explored_m2']:.2f} m2 marked explored on the agent's map "
          f"(wrote {out}/metrics.json, map.png, run.mcap{', episode.gif' if args.video else ''}"
          f"{f'; the bag {args.record}' if args.record else ''})")
    return 0


REPLAY_FLAGS = {"depth_topic": "--depth-topic", "info_topic": "--info-topic", "odom_topic": "--odom-topic",
                "base_frame": "--base-frame", "camera_height_m": "--camera-height", "max_depth_m": "--max-depth"}
"""The :class:`~symnav.robot.bagstream.BagOptions` field behind each flag of ``replay``: a sentence of the library
that names "the depth_topic option" names "the --depth-topic option" on the command line."""


def cmd_replay(args: argparse.Namespace) -> int:
    try:
        return _replay(args)
    except SymnavError as err:
        if type(err) is not SymnavError:
            raise
        named = re.sub(r"\bthe (\w+) option\b", lambda m: f"the {REPLAY_FLAGS.get(m[1], m[1])} option", str(err))
        raise SymnavError(named) from None


def _replay(args: argparse.Namespace) -> int:
    from symnav.eval.replay import replay
    from symnav.robot.bagstream import BagOptions

    bag = BagOptions(depth_topic=args.depth_topic, info_topic=args.info_topic, odom_topic=args.odom_topic,
                     base_frame=args.base_frame, camera_height_m=args.camera_height, max_depth_m=args.max_depth,
                     sync_tolerance_s=args.sync_tolerance_ms / 1000.0)
    result = replay(args.recording, args.out, pose_mode=args.pose_mode, bag=bag, force=args.force)
    if "recovered" in result:
        print(f"{args.recording}: {result['recovered']}")
    skipped = "".join(f", {n} skipped ({why})" for why, n in result["frames_skipped"].items())
    recorded = result["recorded_map_explored_m2"]
    source = "" if recorded is None else f"; the recorded run's agent marked {recorded:.2f} m2"
    print(f"replay of {args.recording}, {result['frames']} frames{skipped} ({result['pose_mode']}): "
          f"{result['explored_m2']:.2f} m2 marked explored on the agent's map{source} (wrote "
          f"{args.out}/map.png, map.yaml, map.pgm, poses.csv, run.mcap, replay.json)")
    return 0


def _train_settings(args: argparse.Namespace):
    """``train``'s and ``imitate``'s settings: the network's ``--preset`` sizes, then ``--config``, then ``--set``."""
    from symnav.config import load_config
    from symnav.policy.networks import net_config
    from symnav.rl.trainer import TrainSettings

    preset = TrainSettings(net=net_config(args.policy, args.preset or "default"))
    return load_config(TrainSettings, args.config, args.set, base=preset)


def cmd_train(args: argparse.Namespace) -> int:
    from symnav.rl.trainer import train

    settings = _train_settings(args)
    result = train(
        args.policy, args.scenes, args.steps, envs=args.envs, seed=args.seed, out=args.out,
        net=settings.net, ppo=settings.ppo, env=settings.env, init=args.init, threads=args.threads,
    )
    _print_trained(args, result)
    return 0


def cmd_imitate(args: argparse.Namespace) -> int:
    from symnav.rl.trainer import imitate

    settings = _train_settings(args)
    result = imitate(
        args.policy, args.teacher, args.scenes, args.steps, envs=args.envs, seed=args.seed, out=args.out,
        net=settings.net, imitation=settings.imitation, env=settings.env, threads=args.threads,
    )
    _print_trained(args, result)
    return 0


def _print_trained(args: argparse.Namespace, result) -> None:
    state = result.state
    area = f"; last mean episode area {state.curve[-1][1]:.1f} m2" if state.curve else ""
    print(f"trained {args.policy}: {state.steps} steps, {state.updates} updates in {state.wall_s:.0f} s{area} "
          f"(weights for --checkpoint in {result.out / 'policy'})")


def cmd_evaluate(args: argparse.Namespace) -> int:
    from symnav.eval.evaluate import EvalConfig, evaluate, merge, parse_shard

    if args.merge:
        if len(args.merge) < 2:
            raise SymnavError("--merge takes the output folder, then the folders of the shards; give OUT DIR...")
        results = merge(args.merge[0], args.merge[1:])
        print(f"merged {len(args.merge) - 1} shards: {results['summary']['episodes']} episodes, "
              f"{results['summary']['mean']:.2f} m2 (wrote {args.merge[0]}/results.json)")
        return 0
    missing = [flag for flag, value in (("--policy", args.policy), ("--scenes", args.scenes), ("--out", args.out))
               if value is None]
    if missing:
        raise SymnavError(f"evaluate needs {', '.join(missing)}; give them, or --merge OUT DIR... to join shards.")
    shard = parse_shard(args.shard) if args.shard else (0, 1)

    cfg = EvalConfig(policy=args.policy, scenes=args.scenes, seeds=args.seeds, steps=args.steps,
                     checkpoint=args.checkpoint, deterministic=args.deterministic, early=args.early_decisions,
                     batch=args.batch, options=_policy_settings(args), agent=_agent_config(args))
    results = evaluate(cfg, args.out, workers=args.workers, shard=shard)
    summary = results["summary"]
    if not results["complete"]:
        raise SymnavError(
            f"{summary['failed']} of {summary['failed'] + summary['episodes']} episodes failed, so the evaluation "
            f"is incomplete (tracebacks in {args.out}/failed.jsonl; {args.out}/results.json covers the others); fix "
            f"the cause and run the same command again to retry them."
        )
    ratio = summary["coverage"]
    spread = (f"{summary['mean']:.2f} m2, {100 * ratio['mean']:.1f}% of the seeable area, at T={args.steps} in one "
              "run (no standard deviation from one run; pass --seeds 2 or more for one)" if args.seeds == 1 else
              f"{summary['mean']:.2f} +- {summary['std']:.2f} m2, {100 * ratio['mean']:.1f} +- "
              f"{100 * ratio['std']:.1f}% of the seeable area, at T={args.steps} over {args.seeds} runs")
    print(f"{args.policy} on {args.scenes}: {spread} (wrote {args.out}/results.json)")
    return 0


def cmd_states(args: argparse.Namespace) -> int:
    from symnav.eval.evaluate import EvalConfig
    from symnav.experiments.states import sample_states, write_states
    from symnav.world import episodes

    cfg = EvalConfig(policy=args.policy, scenes=args.scenes, seeds=1, steps=args.steps, checkpoint=args.checkpoint,
                     agent=_agent_config(args))
    indices = list(range(min(args.episodes, len(episodes(args.scenes)))))
    tensors = sample_states(cfg, indices, args.count)
    write_states(Path(args.out), tensors)
    plural = "s" if len(indices) > 1 else ""
    print(f"wrote {args.out}: {len(tensors['states'])} decision states of {args.policy} from the first "
          f"{len(indices)} episode{plural} of {args.scenes} (for `symnav invariance --states {args.out}`)")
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
    elif args.data_command == "export-rosmap":
        from symnav.io import claim_output_dir
        from symnav.world import load_scene
        from symnav.world.rosmap import export_scene

        scene = load_scene(args.scene)
        with claim_output_dir(args.out, {"command": "data export-rosmap", "scene": args.scene}, force=args.force):
            yaml_path = export_scene(scene, args.out)
        print(f"wrote {yaml_path} and its map.pgm: {scene.name}, {scene.shape[1]} x {scene.shape[0]} cells of "
              f"{scene.res:g} m, {scene.navigable_area_m2:.1f} m2 navigable (explore it with --scene "
              f"rosmap:{yaml_path})")
    else:
        status = gibson.data_status()
        print(f"cache {status.cache}: {status.cached} of {len(status.floors)} real floors converted"
              + ("" if status.cached else " (run `symnav data fetch`)"))
        for floor in status.floors:
            print(floor)
        print("procedural:small:SEED, procedural:large:SEED and rosmap:PATH.yaml need no download; splits: "
              + ", ".join(SPLITS))
    return 0


def cmd_predictor(args: argparse.Namespace) -> int:
    if args.predictor_command == "dataset":
        return _predictor_dataset(args)
    if args.predictor_command == "quality":
        from symnav.policy.predictor import load_predictor
        from symnav.predict.dataset import load_dataset
        from symnav.predict.quality import quality

        model, _ = load_predictor(args.predictor)
        data = load_dataset(args.dataset, model.cfg.target, factor=model.cfg.factor)
        figures = {split: quality(model, data, index) for split, index in data.by_split().items()}
        if args.json:
            print(json.dumps(figures))
        for split, f in ({} if args.json else figures).items():
            print(f"{args.predictor} on {split} ({f['states']} states of {args.dataset}): bce {f['bce']:.4f}, iou "
                  f"{f['iou']:.3f}, gain error {f['gain_error']:.3f}, gain rank {f['gain_rank']:.3f}")
        return 0
    from symnav.predict.train import TrainConfig, train_predictor

    cfg = TrainConfig(arch=args.arch, dataset=args.dataset, target=args.target, seed=args.seed, epochs=args.epochs,
                      batch=args.batch, lr=args.lr)
    state = train_predictor(cfg, args.out, progress=sys.stderr.isatty())
    print(f"trained predictor {args.arch} (seed {args.seed}): {state['epoch']} epochs, {state['updates']} updates, "
          f"validation loss {state['val_loss']:.4f} (wrote {args.out}/model.safetensors)")
    return 0


def _predictor_dataset(args: argparse.Namespace) -> int:
    from symnav.eval.evaluate import parse_shard
    from symnav.predict.config import DatasetConfig
    from symnav.predict.dataset import build, merge

    if args.merge:
        if len(args.merge) < 2:
            raise SymnavError("--merge takes the output folder, then the folders of the shards; give OUT DIR...")
        header = merge(args.merge[0], args.merge[1:])
    else:
        if args.out is None:
            raise SymnavError("predictor dataset needs --out DIR (or --merge OUT DIR... to join shards).")
        cfg = DatasetConfig(splits=tuple(args.splits), visits=tuple(args.visits), every=args.every, crop=args.crop,
                            steps=args.steps, episodes=args.episodes, max_gb=args.max_gb, agent=_agent_config(args))
        header = build(cfg, args.out, workers=args.workers or 1, shard=parse_shard(args.shard) if args.shard else
                       (0, 1), progress=sys.stderr.isatty())
    states = sum(entry["states"] for entry in header["shards"])
    episodes = sum(len(entry["jobs"]) for entry in header["shards"])
    print(f"gain dataset: {states} states of {episodes} episodes (wrote {args.out or args.merge[0]}/dataset.json)")
    return 0


def cmd_bench(args: argparse.Namespace) -> int:
    from symnav import bench

    figures = bench.run(nets=args.nets, train=args.train, steps=args.steps, batch=args.batch, record=args.record,
                        gain=args.gain)
    print(json.dumps(figures, indent=1) if args.json else bench.format_table(figures))
    return 0


def cmd_reproduce(args: argparse.Namespace) -> int:
    from symnav.experiments.reproduce import reproduce
    from symnav.experiments.spec import load_benchmark

    spec = load_benchmark(args.benchmark, args.set)
    out = Path(args.out) if args.out else Path("results") / spec.name
    if args.lane or args.ready_only:
        from symnav.experiments.lanes import evaluate_ready, train_lane

        if args.lane:
            train_lane(spec)
        else:
            evaluate_ready(spec, out, workers=args.workers or 1)
        return 0
    report = reproduce(args.benchmark, out, args.set, workers=args.workers, train_missing=args.train_missing)
    print(f"wrote {report}, {out / 'results.json'} and {out / 'figures'}/")
    return 0


def cmd_validate(args: argparse.Namespace) -> int:
    from symnav.experiments.lanes import summary_table, validate
    from symnav.experiments.spec import load_benchmark

    spec = None if args.benchmark is None else load_benchmark(args.benchmark)
    validate(args.scenes, args.out, args.policies, seeds=args.seeds, steps=args.steps, spec=spec,
             modes=tuple(args.modes), workers=args.workers)
    print(summary_table(args.out, args.against))
    return 0


class _Formatter(argparse.ArgumentDefaultsHelpFormatter, argparse.RawDescriptionHelpFormatter):
    """Help with every option's default (left out where there is none, or where the help text says it), and scene
    specs such as procedural-small/train never broken at a hyphen."""

    def _get_help_string(self, action: argparse.Action) -> str:
        default = action.default
        if default is None or default is False or default == [] or "default" in (action.help or ""):
            return action.help or ""
        return super()._get_help_string(action)

    def _split_lines(self, text: str, width: int) -> list[str]:
        return textwrap.wrap(" ".join(text.split()), width, break_on_hyphens=False)  # keep specs whole


class _Parser(argparse.ArgumentParser):
    """An argparse parser whose usage errors are one ``error: ...`` line and exit status 2, as every bad input;
    ``commands`` are its subcommands."""

    summary = ""
    commands: dict[str, _Parser] = {}  # noqa: RUF012 (replaced, never mutated, per parser)

    def error(self, message: str):
        self.exit(2, f"error: {self.prog}: {message}; see `{self.prog} --help`.\n")


def _agent_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--no-noise", action="store_true", help="turn actuation and odometry noise off")
    p.add_argument("--pose-mode", choices=["oracle", "odometry", "scanmatch"],
                   help="pose estimate of the mapper (default: mapper.pose_mode of the config, scanmatch)")
    p.add_argument("--config", metavar="FILE.yaml", help="YAML file of agent settings (sim, mapper, planner)")
    _set_option(p)


def _set_option(p: argparse.ArgumentParser, example: str = "mapper.map_size=1201") -> None:
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help=f"override one setting, e.g. {example} (repeatable)")


def _force_option(p: argparse.ArgumentParser) -> None:
    p.add_argument("--force", action="store_true",
                   help="replace another run held by the output folder (without it such a folder is refused; the "
                        "same command again always redoes its own run)")


def _training_options(p: argparse.ArgumentParser) -> None:
    """The options ``train`` and ``imitate`` share."""
    p.add_argument("--policy", required=True, help=f"network to train: {', '.join(LEARNED)}")
    p.add_argument("--scenes", default="procedural-small/train", help="split of the training episodes")
    p.add_argument("--steps", type=_count(1), required=True, help="low-level environment steps over all ranks")
    p.add_argument("--envs", type=_count(1), default=4, help="subprocess environments per rank")
    p.add_argument("--seed", type=_count(0), default=0, help="training seed")
    p.add_argument("--preset", choices=["default", "paper"],
                   help="network sizes, before --config and --set net.* (default: the default preset)")
    p.add_argument("--threads", type=_count(1), default=1, help="torch threads per rank")
    p.add_argument("--config", metavar="FILE.yaml", help="YAML file of training settings (ppo, imitation, env, net)")
    _set_option(p, "ppo.lr=0.0001 or net.actor_hidden=256")
    p.add_argument("--out", required=True, metavar="DIR", help="run folder (a new one, or this run's to resume)")


def _policy_options(p: argparse.ArgumentParser, default: str | None = None, required: bool = True) -> None:
    names = ", ".join(POLICIES)
    if default is None:
        p.add_argument("--policy", required=required, help=f"global policy: {names}")
    else:
        p.add_argument("--policy", default=default, help=f"global policy: {names}")
    p.add_argument("--checkpoint", metavar="DIR",
                   help="folder with model.safetensors + config.json of a learned policy (default: the shipped "
                        "weights)")
    p.add_argument("--option", action="append", default=[], metavar="KEY=VALUE",
                   help="a setting of the policy itself, e.g. c_m=3 (repeatable; an unknown one lists the "
                        "policy's settings)")


def _policy_settings(args: argparse.Namespace) -> dict:
    """The ``--option KEY=VALUE`` settings of the policy, values read as YAML scalars."""
    from symnav.config import apply_overrides

    if any("." in item.partition("=")[0] for item in args.option):
        raise SymnavError(f"--option takes KEY=VALUE with a plain KEY, got {args.option}; e.g. --option c_m=3.")
    return apply_overrides({}, args.option)


def _explore_parser(sub) -> None:
    p = _command(sub, "explore", "run one episode and write metrics.json and map.png", cmd_explore)
    p.add_argument("--scene", default="procedural:small:0", help="scene or split spec (see `symnav data list`)")
    _policy_options(p, default=DEFAULT_POLICY)
    p.add_argument("--steps", type=_count(0), default=task_value("episode_steps"),
                   help="low-level steps of the episode")
    p.add_argument("--seed", type=_count(0), default=0, help="seed of the noise and of the policy")
    p.add_argument("--episode", type=_count(0), default=0, help="index of the episode when --scene is a split")
    p.add_argument("--start", type=_start, metavar="X,Y,THETA",
                   help="start pose in the scene frame, metres and radians (default: the episode's start)")
    _agent_options(p)
    p.add_argument("--video", action="store_true", help="also write episode.gif")
    p.add_argument("--record", metavar="DIR", help="also stream what the agent sensed into the ROS 2 bag (MCAP) DIR")
    p.add_argument("--out", metavar="DIR",
                   help=f"output folder (default: a new folder {DEFAULT_OUT}, {DEFAULT_OUT}-2, ..., never an "
                        "earlier run's)")
    _force_option(p)


def _replay_parser(sub) -> None:
    p = _command(sub, "replay", "map a ROS 2 bag or a recording (symnav explore --record) without the simulator",
                 cmd_replay)
    p.add_argument("recording", help="ROS 2 bag (folder or .mcap file) or folder with recording.npz (docs/robot.md)")
    for kind in ("depth", "info", "odom"):
        p.add_argument(f"--{kind}-topic", metavar="TOPIC", help=f"the bag's {kind} topic (default: found by type)")
    p.add_argument("--base-frame", help="the robot's frame on the floor (default: the odometry's child frame)")
    p.add_argument("--camera-height", type=float, metavar="M",
                   help="camera height above the floor, for a bag without /tf_static (default: from /tf_static)")
    p.add_argument("--max-depth", type=float, metavar="M",
                   help="depth camera's range (default: the recording's own, else 10 m)")
    p.add_argument("--sync-tolerance-ms", type=float, default=20.0,
                   help="largest gap between a depth frame and its odometry")
    p.add_argument("--pose-mode", choices=["odometry", "scanmatch"],
                   help="pose estimate of the mapper (default: the recording's)")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder")
    _force_option(p)


def _train_parser(sub) -> None:
    p = _command(sub, "train", "train a global-policy network with PPO (also under torchrun)", cmd_train)
    _training_options(p)
    p.add_argument("--init", metavar="DIR",
                   help="start from this exported policy/ folder (same network), e.g. after imitate")


def _imitate_parser(sub) -> None:
    p = _command(sub, "imitate", "train a global-policy network by DAgger on a teacher's labels", cmd_imitate)
    _training_options(p)
    privileged = [name for name, teacher in TEACHERS.items() if teacher.privileged]
    p.add_argument("--teacher", required=True,
                   help=f"{', '.join(TEACHERS)} (privileged, seeing the true floor: {', '.join(privileged)})")


def _evaluate_parser(sub) -> None:
    p = _command(sub, "evaluate", "every episode of a split once per seed; results.json", cmd_evaluate)
    _policy_options(p, required=False)
    p.add_argument("--scenes", help="split or scene spec, e.g. mp3d/test (required but with --merge)")
    p.add_argument("--seeds", type=_count(1), default=5, help="runs over the split (seeds 0 .. SEEDS-1)")
    p.add_argument("--steps", type=_count(1), default=task_value("episode_steps"),
                   help="low-level steps per episode (T)")
    p.add_argument("--deterministic", action="store_true", help="take the most likely goal instead of sampling")
    p.add_argument("--early-decisions", action="store_true",
                   help="decide again as soon as the goal is reached, blocked or unreachable (oracle, oracle-map, "
                   "frontier-labels)")
    p.add_argument("--workers", type=_count(1), help="parallel worker processes (default: one per core)")
    p.add_argument("--batch", type=_count(1), default=1,
                   help="episodes each worker steps together, a learned network deciding for all of them in one "
                   "forward pass (default 1: every record exactly as the episode alone gives it)")
    _agent_options(p)
    p.add_argument("--shard", metavar="K/N", help="run only the K-th (from 0) of N disjoint parts of the episodes, "
                   "e.g. one per machine or SLURM array task; join them with --merge")
    p.add_argument("--merge", nargs="+", metavar=("OUT", "DIR"),
                   help="join the folders DIR... of all N shards into OUT, as one unsharded run writes it")
    p.add_argument("--out", metavar="DIR", help="output folder (the same command resumes it; required but with "
                   "--merge)")


def _states_parser(sub) -> None:
    p = _command(sub, "states", "sample decision states of a policy's evaluation episodes, for `invariance`",
                 cmd_states)
    _policy_options(p, default="fbe")
    p.add_argument("--scenes", required=True, help="split or scene spec whose episodes are replayed")
    p.add_argument("--episodes", type=_count(1), default=8, help="replay the first EPISODES episodes (run 0)")
    p.add_argument("--count", type=_count(1), default=64, help="states kept, evenly spaced over the decisions")
    p.add_argument("--steps", type=_count(1), default=task_value("episode_steps"), help="low-level steps per episode")
    _agent_options(p)
    p.add_argument("--out", required=True, metavar="FILE.safetensors",
                   help="states file: 'states' (N, 8, G, G) float32 and 'frontiers' (N, G, G) uint8")


def _invariance_parser(sub) -> None:
    p = _command(sub, "invariance", "the critic's rotation spread and feature similarity (paper's appendix)",
                 cmd_invariance)
    _policy_options(p)
    p.add_argument("--states", required=True, metavar="FILE.safetensors",
                   help="states with key 'states' (N, 8, G, G), e.g. from `symnav states`")
    p.add_argument("--rotations", type=_count(2), default=24, help="rotations K over the full turn")
    p.add_argument("--seed", type=_count(0), default=0, help="initialisation seed when no --checkpoint is given")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder")


def _reproduce_parser(sub) -> None:
    p = _command(sub, "reproduce", "the paper's experiments from a benchmark file, ending in report.html",
                 cmd_reproduce)
    p.add_argument("benchmark", help="benchmark YAML file, e.g. benchmarks/paper.yaml")
    p.add_argument("--out", metavar="DIR", help="output folder (default: results/<the benchmark's name>, so that two "
                   "benchmarks never share one; re-run the same command to resume)")
    p.add_argument("--workers", type=_count(1), help="parallel evaluation workers (default: one per CPU core)")
    p.add_argument("--train-missing", action="store_true",
                   help="train the runs whose weights are not shipped in the checkpoint layout (without it they are "
                        "named, with their estimated training time, after the shipped runs are evaluated)")
    mode = p.add_mutually_exclusive_group()
    mode.add_argument("--lane", action="store_true",
                      help="only train: one lane that trains and ships the missing runs, each claimed first (start "
                           "one lane per core; nothing is evaluated)")
    mode.add_argument("--ready-only", action="store_true",
                      help="only evaluate, beside training lanes: classical policies and shipped runs, looking "
                           "again every 5 minutes for runs shipped since (--workers, default 1; no report)")
    _set_option(p)


def _validate_parser(sub) -> None:
    p = _command(sub, "validate", "evaluate policies and a benchmark's shipped stages on validation splits; a table",
                 cmd_validate)
    p.add_argument("--scenes", nargs="+", required=True, help="splits, e.g. procedural-small/val")
    p.add_argument("--policies", nargs="*", default=[], help="classical (or shipped learned) policies to evaluate")
    p.add_argument("--benchmark", help="also ship and evaluate every stage of this benchmark file's seed-0 runs "
                   "on its Table 2 domain, under each stage's recipe")
    p.add_argument("--modes", nargs="+", default=["sample"], choices=["sample", "argmax"],
                   help="the networks' goals: sampled (the paper's rule) and/or the most likely (argmax)")
    p.add_argument("--seeds", type=_count(1), default=3, help="runs over each split")
    p.add_argument("--steps", type=_count(1), default=task_value("episode_steps"), help="low-level steps (T)")
    p.add_argument("--workers", type=_count(1), help="parallel worker processes (default: one per core)")
    p.add_argument("--against", help="say per split whether each policy beats this one, e.g. random")
    p.add_argument("--out", required=True, metavar="DIR", help="folder of the evaluations (resumable); one "
                   "sub-folder a split when there are several")


def _data_parser(sub) -> None:
    p = _command(sub, "data", "fetch, list or export the floor maps", cmd_data)
    data = _subcommands(p, "data_command")
    _command(data, "fetch", "download and convert the Matterport3D and S3DIS floors (SHA-256 checked)", cmd_data)
    _command(data, "list", "every floor: area, cached or not, excluded and why", cmd_data)
    export = _command(data, "export-rosmap", "write a scene as a ROS map_server map (map.yaml + map.pgm)", cmd_data)
    export.add_argument("scene", help="scene spec: procedural:small:SEED, mp3d:<floor>, s3dis:<floor>, rosmap:PATH")
    export.add_argument("--out", required=True, metavar="DIR", help="folder for map.yaml and map.pgm")
    _force_option(export)
    _list_commands(p, data, p.summary)


def _predictor_parser(sub) -> None:
    from symnav.predict.config import DatasetConfig

    defaults = DatasetConfig()
    p = _command(sub, "predictor", "build the gain predictor's dataset and train the predictor", cmd_predictor)
    predictor = _subcommands(p, "predictor_command")
    data = _command(predictor, "dataset", "decision states of training floors with their unseen-floor labels and "
                    "exact gains", cmd_predictor)
    data.add_argument("--splits", nargs="+", default=list(defaults.splits), help="training splits visited")
    data.add_argument("--visits", nargs="+", default=list(defaults.visits), help="explorers, in turn per episode")
    data.add_argument("--every", type=_count(1), default=defaults.every, help="keep every EVERY-th decision")
    data.add_argument("--crop", type=_count(8), default=defaults.crop, help="map cells of the square kept")
    data.add_argument("--steps", type=_count(1), default=defaults.steps, help="low-level steps per episode")
    data.add_argument("--episodes", type=_count(1), help="only the first EPISODES episodes of each split")
    data.add_argument("--max-gb", type=float, default=defaults.max_gb, help="bound of the packed states")
    data.add_argument("--workers", type=_count(1), help="parallel worker processes (default 1)")
    data.add_argument("--shard", metavar="K/N", help="build only the K-th of N disjoint parts; join with --merge")
    data.add_argument("--merge", nargs="+", metavar=("OUT", "DIR"), help="join the shards' folders DIR... into OUT")
    data.add_argument("--out", metavar="DIR", help="output folder (the same command resumes it)")
    _agent_options(data)
    fit = _command(predictor, "train", "train a gain predictor on a dataset (resumable)", cmd_predictor)
    fit.add_argument("--arch", required=True, help="predictor architecture: p4-unet or plain-unet")
    fit.add_argument("--dataset", required=True, metavar="DIR", help="dataset folder (`predictor dataset`)")
    fit.add_argument("--target", default="visible", help="what it learns: the label visible or free, or the exact "
                     "gain, cast")
    fit.add_argument("--seed", type=int, default=0, help="training seed")
    fit.add_argument("--epochs", type=_count(1), default=8, help="passes over the training states")
    fit.add_argument("--batch", type=_count(1), default=16, help="states per update")
    fit.add_argument("--lr", type=float, default=2e-3, help="Adam learning rate")
    fit.add_argument("--out", required=True, metavar="DIR", help="output folder (the same command resumes it)")
    check = _command(predictor, "quality", "a predictor's held-out quality on a dataset (bce, iou, gain error and "
                     "rank)", cmd_predictor)
    check.add_argument("--predictor", required=True, metavar="DIR", help="predictor folder (`predictor train`)")
    check.add_argument("--dataset", required=True, metavar="DIR", help="dataset folder, e.g. of a test split")
    check.add_argument("--json", action="store_true", help="print the figures as JSON")
    _list_commands(p, predictor, p.summary)


def _bench_parser(sub) -> None:
    p = _command(sub, "bench", "measure the speed of the loop, the networks and training", cmd_bench)
    p.add_argument("--json", action="store_true", help="print the figures as JSON instead of a table")
    p.add_argument("--nets", action="store_true", help="also time every network and preset")
    p.add_argument("--train", action="store_true", help="also measure PPO training throughput")
    p.add_argument("--batch", action="store_true", help="also time 8 s-ans evaluation episodes alone and batched")
    p.add_argument("--gain", action="store_true", help="also time the frontier-gain explorer against frontier")
    p.add_argument("--record", action="store_true",
                   help="also measure the peak memory of 1,000- and 10,000-step explore --record runs")
    p.add_argument("--steps", type=_count(1), default=task_value("episode_steps"),
                   help="low-level steps per loop measurement (T)")


# one parser function per subcommand, in --help order
SUBCOMMANDS = (_explore_parser, _replay_parser, _train_parser, _imitate_parser, _evaluate_parser, _states_parser,
               _invariance_parser, _reproduce_parser, _validate_parser, _data_parser, _predictor_parser,
               _bench_parser)


def _subcommands(parser: _Parser, dest: str):
    """The subcommands of ``parser``, kept in ``parser.commands``; its description lists them once built."""
    parser.commands = {}
    return parser.add_subparsers(dest=dest, required=True, metavar="COMMAND", parser_class=_Parser,
                                 help="one of the commands listed above")


def _command(sub, name: str, summary: str, run) -> _Parser:
    """Subcommand ``name`` of ``sub`` (its summary is its description), running ``run``."""
    p = sub.add_parser(name, description=summary[0].upper() + summary[1:] + ".", formatter_class=_Formatter)
    p.summary = p.description
    p.set_defaults(run=run)
    return p


def _list_commands(parser: _Parser, sub, title: str) -> None:
    """Name every subcommand, with its summary, in ``parser``'s description."""
    parser.commands = dict(sub.choices)
    width = max(map(len, parser.commands))
    listing = "\n".join(f"  {name:<{width}}  {p.summary}" for name, p in parser.commands.items())
    parser.description = f"{title}\n\ncommands (`{parser.prog} COMMAND --help` for each):\n{listing}"


def build_parser() -> _Parser:
    parser = _Parser(prog="symnav", formatter_class=_Formatter)
    sub = _subcommands(parser, "command")
    for add in SUBCOMMANDS:
        add(sub)
    _list_commands(parser, sub, __doc__.splitlines()[0])
    return parser


def _check_command(parser: _Parser, argv: list[str]) -> None:
    """A misspelled subcommand (or data subcommand) gets a "did you mean ...?" (argparse only lists the choices)."""
    for word in (a for a in argv if not a.startswith("-")):
        if not parser.commands:
            return
        if word not in parser.commands:
            names = list(parser.commands)
            parser.exit(2, f"error: unknown command '{word}' of {parser.prog}{did_you_mean(word, names)}; the "
                           f"commands are: {', '.join(names)}.\n")
        parser = parser.commands[word]


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    argv = sys.argv[1:] if argv is None else list(argv)
    try:
        _check_command(parser, argv)
        args = parser.parse_args(argv)
    except SystemExit as done:  # --help (0) or a usage error (2), already printed
        return int(done.code or 0)
    try:
        return args.run(args)
    except FolderHeld as err:
        print(f"error: {err.sentence()}", file=sys.stderr)
        return 2
    except SymnavError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # output piped into a reader that stopped (e.g. `| head`)
        return 0
    except KeyboardInterrupt:
        print("error: interrupted; the same command again resumes or redoes its run.", file=sys.stderr)
        return 130


if __name__ == "__main__":
    raise SystemExit(main())
