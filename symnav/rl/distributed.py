"""Decentralised PPO across processes and machines with ``torch.distributed`` (docs/design.md, "Training").

Every rank runs its own environments and collects its own rollouts; the ranks meet only to average gradients
(one all-reduce per minibatch, as habitat-baselines' DD-PPO does), to normalise advantages over the union of
their rollouts and to agree on logged figures. Rank 0 alone reads and writes the output folder and sends what it
read to the others, so the other machines need no shared file system.

Launch, one machine with two ranks (gloo on CPU)::

    torchrun --standalone --nproc_per_node=2 -m symnav train --policy s-ans --scenes procedural-small/train \\
        --steps 2000000 --envs 4 --seed 0 --out runs/s-ans

Launch on a cluster, N machines with R ranks each (one GPU per rank uses nccl): run the same line on every
machine, naming one of them as the rendezvous point::

    torchrun --nnodes=N --nproc_per_node=R --rdzv_backend=c10d --rdzv_endpoint=HOST0:29500 \\
        --rdzv_id=s-ans-0 -m symnav train --policy s-ans --scenes procedural-small/train \\
        --steps 20000000 --envs 4 --seed 0 --out /scratch/runs/s-ans

``--steps`` counts the low-level steps of all ranks together and ``--envs`` is per rank. Under SLURM, wrap the
line in ``srun --ntasks-per-node=1`` with ``HOST0`` the first host of ``$SLURM_JOB_NODELIST``. To resume after a
failure, launch the same line again: rank 0 reloads the last checkpoint of ``--out`` and broadcasts it. A run is
tied to its number of ranks (it changes the data every update sees), so resume with the same N x R.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Any

import torch
import torch.distributed as dist


@dataclass(frozen=True)
class Ranks:
    """This process's place among the training processes; a lone process is rank 0 of 1."""

    rank: int = 0
    world_size: int = 1
    device: torch.device = torch.device("cpu")

    @property
    def is_main(self) -> bool:
        return self.rank == 0

    def all_reduce_sum(self, tensor: torch.Tensor) -> torch.Tensor:
        """Sum ``tensor`` over the ranks, in place; returns it."""
        if self.world_size > 1:
            dist.all_reduce(tensor, op=dist.ReduceOp.SUM)
        return tensor

    def all_reduce_mean(self, tensor: torch.Tensor) -> torch.Tensor:
        """Average ``tensor`` over the ranks, in place; returns it."""
        return self.all_reduce_sum(tensor).div_(self.world_size)

    def average_gradients(self, params: list[torch.nn.Parameter]) -> None:
        """Replace every gradient by its mean over the ranks (one all-reduce of the flattened gradients)."""
        if self.world_size == 1:
            return
        grads = [p.grad for p in params if p.grad is not None]
        flat = self.all_reduce_mean(torch.cat([g.reshape(-1) for g in grads]))
        offset = 0
        for g in grads:
            g.copy_(flat[offset : offset + g.numel()].view_as(g))
            offset += g.numel()

    def gather(self, obj: Any) -> list[Any] | None:
        """Every rank's ``obj`` in rank order on rank 0; None on the others."""
        if self.world_size == 1:
            return [obj]
        box = [None] * self.world_size if self.is_main else None
        dist.gather_object(obj, box, dst=0)
        return box

    def broadcast(self, obj: Any) -> Any:
        """Rank 0's ``obj`` on every rank (the others pass anything, e.g. None)."""
        if self.world_size == 1:
            return obj
        box = [obj]
        dist.broadcast_object_list(box, src=0)
        return box[0]


def init_ranks(device: str = "auto") -> Ranks:
    """Join the process group that ``torchrun`` describes in the environment, or stay a lone rank.

    ``device="auto"`` takes the rank's local GPU when CUDA is present (backend nccl), else the CPU (gloo).
    """
    world_size = int(os.environ.get("WORLD_SIZE", "1"))
    local_rank = int(os.environ.get("LOCAL_RANK", "0"))
    if device == "auto":
        device = f"cuda:{local_rank}" if torch.cuda.is_available() else "cpu"
    dev = torch.device(device)
    if dev.type == "cuda":
        torch.cuda.set_device(dev)
    if world_size == 1:
        return Ranks(device=dev)
    if not dist.is_initialized():
        dist.init_process_group(backend="nccl" if dev.type == "cuda" else "gloo")
    return Ranks(rank=dist.get_rank(), world_size=dist.get_world_size(), device=dev)


def close_ranks(ranks: Ranks) -> None:
    """Leave the process group that :func:`init_ranks` joined."""
    if ranks.world_size > 1 and dist.is_initialized():
        dist.destroy_process_group()
