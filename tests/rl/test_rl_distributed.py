"""Decentralised PPO: one update of 2 gloo ranks equals one single-process update on the union of their batches,
and a 2-rank ``torchrun`` training run counts the steps of both ranks and keeps their weights equal."""

import json
import os
import socket
import subprocess
import sys
from pathlib import Path

import numpy as np
import torch
import torch.multiprocessing as mp
from rl_standins import G, tiny_net
from safetensors.torch import load_file, save_file

from symnav.rl.distributed import Ranks, close_ranks, init_ranks
from symnav.rl.ppo import Batch, PPOConfig, minibatch_plan, ppo_update

CFG = PPOConfig(lr=1e-2, epochs=2, minibatches=2)
N = 16  # samples per rank
SCRIPT = Path(__file__).with_name("rl_train_script.py")


def rank_batch(rank: int) -> Batch:
    """Different data on each rank; rank 1's advantages are shifted so per-rank normalisation would differ."""
    g = torch.Generator().manual_seed(100 + rank)
    states = (torch.rand(N, 8, G, G, generator=g) < 0.2).float()
    actions = torch.randint(256, (N,), generator=g)
    log_probs = torch.full((N,), -np.log(256.0)) + 0.1 * torch.randn(N, generator=g)
    advantages = torch.randn(N, generator=g) + 3.0 * rank
    returns = torch.randn(N, generator=g)
    return Batch(states, None, actions, log_probs, advantages, returns)


def rank_plan(rank: int) -> list[torch.Tensor]:
    return minibatch_plan(N, CFG, np.random.default_rng(rank))


def update(batch: Batch, plan: list[torch.Tensor], ranks: Ranks) -> dict:
    torch.manual_seed(0)
    model = tiny_net()
    # plain SGD: Adam divides each gradient by its own size, which turns the round-off of a gradient that is
    # nearly zero into a step of any size (machine-dependent), and the test is about the gradients
    opt = torch.optim.SGD(model.parameters(), lr=CFG.lr)
    ppo_update(model, opt, batch, plan, CFG, ranks)
    return model.state_dict()


def rank_main(rank: int, world: int, port: int, out: str) -> None:
    os.environ.update(
        MASTER_ADDR="127.0.0.1", MASTER_PORT=str(port), RANK=str(rank), LOCAL_RANK=str(rank), WORLD_SIZE=str(world)
    )
    torch.set_num_threads(1)
    ranks = init_ranks("cpu")
    try:
        save_file(update(rank_batch(rank), rank_plan(rank), ranks), Path(out) / f"rank-{rank}.safetensors")
    finally:
        close_ranks(ranks)


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_two_ranks_take_the_update_of_one_process_on_the_union_of_their_batches(tmp_path):
    mp.spawn(rank_main, args=(2, free_port(), str(tmp_path)), nprocs=2, join=True)
    got = [load_file(tmp_path / f"rank-{r}.safetensors") for r in range(2)]

    b0, b1 = rank_batch(0), rank_batch(1)
    union = Batch(
        torch.cat([b0.states, b1.states]), None,
        *(torch.cat([getattr(b0, f), getattr(b1, f)]) for f in ("actions", "log_probs", "advantages", "returns")),
    )
    union_plan = [torch.cat([p0, p1 + N]) for p0, p1 in zip(rank_plan(0), rank_plan(1), strict=True)]
    torch.set_num_threads(1)
    expected = update(union, union_plan, Ranks())
    alone = update(b0, rank_plan(0), Ranks())

    # float32 round-off; the update of rank 0's batch alone is a thousand times farther away
    for key, value in expected.items():
        assert torch.equal(got[0][key], got[1][key]), key
        torch.testing.assert_close(got[0][key], value, rtol=0, atol=1e-6)
    assert max((got[0][k] - alone[k]).abs().max().item() for k in alone) > 1e-3


def test_a_torchrun_run_of_two_ranks_counts_both_and_keeps_them_in_step(tmp_path):
    out = tmp_path / "out"
    torchrun = Path(sys.executable).with_name("torchrun")
    subprocess.run(
        [torchrun, "--standalone", "--nproc_per_node=2", SCRIPT, out, "800"],
        check=True, env={**os.environ, "OMP_NUM_THREADS": "1"},
    )
    state = json.loads(next((out / "checkpoints").glob("episode-*/state.json")).read_text())["state"]
    assert (state["episode"], state["updates"], state["steps"]) == (2, 4, 2 * 2 * 100 * 2)
    assert json.loads((out / "run.json").read_text())["ranks"] == 2
    weights = [load_file(tmp_path / f"rank-{r}.safetensors") for r in range(2)]
    for key in weights[0]:
        assert torch.equal(weights[0][key], weights[1][key]), key
    assert len((out / "curve.csv").read_text().splitlines()) == 3
