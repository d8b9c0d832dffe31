"""Small PedRecNet settings for the nn tests (tiny inputs, narrow deconvs, few threads)."""

from __future__ import annotations

import pytest
import torch

from pedrec.nn.config import ModelConfig

TINY = {"backbone": "resnet18", "input_height": 64, "input_width": 64, "deconv_channels": 16}


@pytest.fixture(autouse=True)
def _seed_and_threads():
    # One thread: on shared, busy cores two spinning OpenMP threads made the overfit test ~5x slower.
    threads = torch.get_num_threads()
    torch.manual_seed(0)
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)


@pytest.fixture
def tiny_config() -> ModelConfig:
    return ModelConfig(**TINY)


def make_batch(b: int, j: int = 26, seed: int = 0, **flags: bool) -> dict[str, torch.Tensor]:
    """A loss batch with random targets; every flag on unless set False in ``flags`` (then NaN targets)."""
    g = torch.Generator().manual_seed(seed)

    def flag(name: str, shape: tuple[int, ...]) -> torch.Tensor:
        return torch.full(shape, bool(flags.get(name, True)))

    batch = {
        "joints_2d": torch.rand(b, j, 2, generator=g),
        "joints_2d_valid": flag("joints_2d_valid", (b, j)),
        "joints_3d": torch.rand(b, j, 3, generator=g),
        "joints_3d_valid": flag("joints_3d_valid", (b, j)),
        "visibility": (torch.rand(b, j, generator=g) > 0.5).float(),
        "visibility_supported": flag("visibility_supported", (b, j)),
        "body_orientation": torch.rand(b, 2, generator=g),
        "head_orientation": torch.rand(b, 2, generator=g),
        "has_body_theta": flag("has_body_theta", (b,)),
        "has_body_phi": flag("has_body_phi", (b,)),
        "has_head_theta": flag("has_head_theta", (b,)),
        "has_head_phi": flag("has_head_phi", (b,)),
    }
    # Unlabelled values are NaN placeholders: the loss must never look at them.
    for value, mask in (("joints_2d", "joints_2d_valid"), ("joints_3d", "joints_3d_valid")):
        batch[value][~batch[mask]] = float("nan")
    batch["visibility"][~batch["visibility_supported"]] = float("nan")
    for part in ("body", "head"):
        for k, name in ((0, "theta"), (1, "phi")):
            batch[f"{part}_orientation"][~batch[f"has_{part}_{name}"], k] = float("nan")
    return batch
