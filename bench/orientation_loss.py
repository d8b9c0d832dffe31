"""Compare the orientation losses ("bins_ce" vs the paper's "softargmax_l1") on a synthetic phi task.

Variants: bins_ce (circular read-out, the default), softargmax_l1 with the circular read-out, and
softargmax_l1_linear (linear read-out: the reference's setup).

Each crop shows a two-tone ellipse (warm front half, cool back half) on a noisy background; its image-plane
direction is the body phi label. Both runs train the same PedRecNet from the same random init on the same
image stream for the same number of steps, with only the orientation labels on, then report body-phi MAE and
Acc(22.5)/Acc(45) on held-out crops. Precision defaults to `auto`, chosen as the trainer chooses it
(pedrec.train.precision). Prints one JSON line (with `env`: CPU, capability, precision, threads, torch, GPU).
The defaults (12 steps at batch 16, under a minute on 2 CPU cores) already separate the losses; the second command is
the longer run of docs/model.md:

    .venv/bin/python bench/orientation_loss.py
    .venv/bin/python bench/orientation_loss.py --steps 120 --batch 32 --eval-every 40 --threads 2
"""

from __future__ import annotations

import argparse
import json
import time

import torch

from pedrec.machine import environment_facts
from pedrec.nn.config import ModelConfig
from pedrec.nn.losses import PedRecLoss
from pedrec.nn.model import PedRecNet
from pedrec.skeleton import NUM_JOINTS
from pedrec.train.precision import choose_precision


def make_crops(n: int, size: int, generator: torch.Generator) -> tuple[torch.Tensor, torch.Tensor]:
    """-> (n, 3, size, size) images and (n,) phi in degrees."""
    phi = torch.rand(n, generator=generator) * 360.0
    rad = torch.deg2rad(phi)
    u = torch.stack([torch.cos(rad), -torch.sin(rad)], dim=-1)  # phi 0: image right, 90: image up
    centre = (0.5 + 0.15 * (torch.rand(n, 2, generator=generator) - 0.5)) * size
    major = size * (0.25 + 0.1 * torch.rand(n, generator=generator))
    minor = major * (0.35 + 0.15 * torch.rand(n, generator=generator))
    ys, xs = torch.meshgrid(torch.arange(size) + 0.5, torch.arange(size) + 0.5, indexing="ij")
    p = torch.stack([xs, ys], dim=-1)[None] - centre[:, None, None]  # (n, H, W, 2)
    along = (p * u[:, None, None]).sum(-1)
    across = p[..., 0] * -u[:, None, None, 1] + p[..., 1] * u[:, None, None, 0]
    inside = ((along / major[:, None, None]) ** 2 + (across / minor[:, None, None]) ** 2) <= 1.0
    front = (along > 0).float()
    warm = torch.tensor([1.0, 0.4, 0.1])[:, None, None]
    cool = torch.tensor([0.1, 0.4, 1.0])[:, None, None]
    colour = front[:, None] * warm + (1 - front[:, None]) * cool
    img = 0.3 * torch.rand(n, 3, size, size, generator=generator)
    img = torch.where(inside[:, None], colour, img)
    return (img - 0.45) / 0.25, phi


def make_batch(phi: torch.Tensor) -> dict[str, torch.Tensor]:
    b = phi.shape[0]
    off = torch.zeros(b, NUM_JOINTS, dtype=torch.bool)
    body = torch.stack([torch.full((b,), 0.5), phi / 360.0], dim=-1)
    return {
        "joints_2d": torch.zeros(b, NUM_JOINTS, 2),
        "joints_2d_valid": off,
        "joints_3d": torch.zeros(b, NUM_JOINTS, 3),
        "joints_3d_valid": off,
        "visibility": torch.zeros(b, NUM_JOINTS),
        "visibility_supported": off,
        "body_orientation": body,
        "head_orientation": torch.zeros(b, 2),
        "has_body_theta": torch.zeros(b, dtype=torch.bool),
        "has_body_phi": torch.ones(b, dtype=torch.bool),
        "has_head_theta": torch.zeros(b, dtype=torch.bool),
        "has_head_phi": torch.zeros(b, dtype=torch.bool),
    }


def evaluate(model: PedRecNet, images: torch.Tensor, phi: torch.Tensor, bf16: bool) -> dict[str, float]:
    model.eval()
    with torch.no_grad(), torch.autocast("cpu", dtype=torch.bfloat16, enabled=bf16):
        pred = torch.cat([model(x).orientation[:, 0, 1] for x in images.split(64)]) * 360.0
    model.train()
    err = (pred - phi).abs() % 360.0
    err = torch.minimum(err, 360.0 - err)
    return {
        "mae_deg": round(float(err.mean()), 2),
        "acc22_5": round(float((err <= 22.5).float().mean()), 4),
        "acc45": round(float((err <= 45.0).float().mean()), 4),
    }


#: name -> (orientation_loss, orientation_readout); "softargmax_l1_linear" is the reference exactly.
VARIANTS: dict[str, tuple[str, str]] = {
    "bins_ce": ("bins_ce", "circular"),
    "softargmax_l1": ("softargmax_l1", "circular"),
    "softargmax_l1_linear": ("softargmax_l1", "linear"),
}


def train(variant: str, args: argparse.Namespace, val: tuple[torch.Tensor, torch.Tensor]) -> dict:
    torch.manual_seed(args.seed)
    cfg = ModelConfig(
        backbone=args.backbone,
        input_height=args.size,
        input_width=args.size,
        deconv_channels=args.deconv,
        orientation_loss=VARIANTS[variant][0],
        orientation_readout=VARIANTS[variant][1],
    )
    model = PedRecNet(cfg).train()
    loss_fn = PedRecLoss.from_config(cfg, uncertainty=False)
    opt = torch.optim.AdamW(model.parameters(), lr=args.lr, weight_decay=1e-4)
    fmt = torch.channels_last if args.channels_last else torch.contiguous_format
    model.to(memory_format=fmt)
    gen = torch.Generator().manual_seed(args.seed + 1)
    curve = []
    start = time.perf_counter()
    for step in range(1, args.steps + 1):
        images, phi = make_crops(args.batch, args.size, gen)
        with torch.autocast("cpu", dtype=torch.bfloat16, enabled=args.bf16):
            out = model(images.contiguous(memory_format=fmt))
        total, _ = loss_fn(out, make_batch(phi))
        opt.zero_grad(set_to_none=True)
        total.backward()
        opt.step()
        if step % args.eval_every == 0 or step == args.steps:
            curve.append({"step": step, **evaluate(model, *val, args.bf16)})
    return {"train_s": round(time.perf_counter() - start, 1), "final": curve[-1], "curve": curve}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--backbone", default="resnet18")
    p.add_argument("--size", type=int, default=64, help="square crop size (multiple of 32)")
    p.add_argument("--deconv", type=int, default=32, help="deconv channels")
    p.add_argument("--batch", type=int, default=16)
    p.add_argument("--steps", type=int, default=12)
    p.add_argument("--lr", type=float, default=1e-3)
    p.add_argument("--val", type=int, default=256, help="held-out crops")
    p.add_argument("--eval-every", type=int, default=12)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--precision", default="auto", choices=["auto", "fp32", "bf16"],
                   help="bf16: bf16 autocast; auto: as the trainer chooses (default)")
    p.add_argument("--threads", type=int, default=1,
                   help="torch threads; 1 keeps a shared machine from oversubscribing")
    p.add_argument("--variants", nargs="+", choices=sorted(VARIANTS), default=list(VARIANTS))
    args = p.parse_args()
    torch.set_num_threads(args.threads)
    choice = choose_precision(args.precision, "auto", "cpu", args.backbone, (args.size, args.size))
    args.bf16, args.channels_last = choice.precision == "bf16", choice.channels_last
    val = make_crops(args.val, args.size, torch.Generator().manual_seed(12345))
    result = {"settings": {k: v for k, v in vars(args).items()}, "chance_mae_deg": 90.0}
    for name in args.variants:
        result[name] = train(name, args, val)
    result["precision_choice"] = choice.reason
    result["env"] = environment_facts(choice.precision, choice.channels_last, "cpu")
    print(json.dumps(result))


if __name__ == "__main__":
    main()
