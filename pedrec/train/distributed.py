"""torchrun / DistributedDataParallel helpers (gloo on CPU, nccl on CUDA)."""

from __future__ import annotations

import os
from dataclasses import dataclass

import torch
import torch.distributed as dist


@dataclass(frozen=True)
class DistInfo:
    rank: int = 0
    world: int = 1
    local_rank: int = 0

    @property
    def enabled(self) -> bool:
        return self.world > 1

    @property
    def is_main(self) -> bool:
        return self.rank == 0


def init_distributed(device_type: str) -> DistInfo:
    """Join the process group described by torchrun's environment (WORLD_SIZE > 1); else a single process."""
    world = int(os.environ.get("WORLD_SIZE", "1"))
    if world <= 1:
        return DistInfo()
    rank, local = int(os.environ["RANK"]), int(os.environ.get("LOCAL_RANK", "0"))
    if not dist.is_initialized():
        dist.init_process_group(backend="nccl" if device_type == "cuda" else "gloo")
    return DistInfo(rank, world, local)


def barrier(info: DistInfo) -> None:
    if info.enabled:
        dist.barrier()


def all_reduce_mean(values: dict[str, float], info: DistInfo) -> dict[str, float]:
    """Average a dict of floats over the ranks (same keys on every rank are required)."""
    if not info.enabled or not values:
        return values
    keys = sorted(values)
    t = torch.tensor([values[k] for k in keys], dtype=torch.float64)
    dist.all_reduce(t)
    return {k: float(v) / info.world for k, v in zip(keys, t.tolist(), strict=True)}


def parameter_checksum(module: torch.nn.Module) -> torch.Tensor:
    """A float64 fingerprint of all parameters (sum and a position-weighted sum)."""
    acc = torch.zeros(2, dtype=torch.float64)
    for i, p in enumerate(module.parameters()):
        x = p.detach().double().cpu().reshape(-1)
        acc[0] += x.sum()
        acc[1] += (x * torch.linspace(1.0, 2.0, x.numel(), dtype=torch.float64)).sum() * (i + 1)
    return acc


def ranks_in_sync(module: torch.nn.Module, info: DistInfo) -> bool:
    """True when every rank holds exactly the same parameters (checked via gathered checksums)."""
    if not info.enabled:
        return True
    mine = parameter_checksum(module)
    gathered = [torch.zeros_like(mine) for _ in range(info.world)]
    dist.all_gather(gathered, mine)
    return all(torch.equal(g, gathered[0]) for g in gathered)


def cleanup(info: DistInfo) -> None:
    if info.enabled and dist.is_initialized():
        dist.destroy_process_group()
