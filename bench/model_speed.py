"""PedRecNet speed against its bare backbone: forward (inference) and forward+backward samples/s.

Each figure is the best of --rounds alternating rounds of --iterations steps. Training figures time
forward + loss + backward (no optimizer step) on one fixed random batch; PedRecNet uses the full PedRecLoss
with every label on, the bare backbone the mean of its feature map. Precision and channels_last default to
`auto`, chosen as the trainer chooses them (pedrec.train.precision). Prints one JSON line with
pedrecnet_train_sps, backbone_train_sps, ratio (= pedrecnet / backbone, training), pedrecnet_infer_sps,
backbone_infer_sps and `env` (CPU, capability, precision, threads, torch, GPU). The defaults take well under a
minute on 2 CPU cores; the second command is the paper's model:

    .venv/bin/python bench/model_speed.py
    .venv/bin/python bench/model_speed.py --backbone resnet50 --size 256x192 --iterations 5 --rounds 3 --threads 2
"""

from __future__ import annotations

import argparse
import json
import time
from collections.abc import Callable

import torch

from pedrec.machine import environment_facts
from pedrec.nn.backbones import build_backbone
from pedrec.nn.config import ModelConfig
from pedrec.nn.losses import PedRecLoss
from pedrec.nn.model import PedRecNet, count_parameters
from pedrec.skeleton import NUM_JOINTS
from pedrec.train.precision import choose_precision

LAYOUTS = {"auto": "auto", "on": True, "off": False}


def parse_size(text: str) -> tuple[int, int]:
    try:
        h, w = (int(v) for v in text.lower().split("x"))
    except ValueError as exc:
        raise argparse.ArgumentTypeError(f"size must be HxW, e.g. 256x192, got {text!r}") from exc
    return h, w


def full_batch(b: int, device: torch.device) -> dict[str, torch.Tensor]:
    on = torch.ones(b, NUM_JOINTS, dtype=torch.bool, device=device)
    flags = torch.ones(b, dtype=torch.bool, device=device)
    return {
        "joints_2d": torch.rand(b, NUM_JOINTS, 2, device=device),
        "joints_2d_valid": on,
        "joints_3d": torch.rand(b, NUM_JOINTS, 3, device=device),
        "joints_3d_valid": on,
        "visibility": (torch.rand(b, NUM_JOINTS, device=device) > 0.5).float(),
        "visibility_supported": on,
        "body_orientation": torch.rand(b, 2, device=device),
        "head_orientation": torch.rand(b, 2, device=device),
        "has_body_theta": flags,
        "has_body_phi": flags,
        "has_head_theta": flags,
        "has_head_phi": flags,
    }


def samples_per_s(step: Callable[[], None], batch: int, iterations: int, warmup: int, device: torch.device) -> float:
    def sync() -> None:
        if device.type == "cuda":
            torch.cuda.synchronize(device)

    for _ in range(warmup):
        step()
    sync()
    start = time.perf_counter()
    for _ in range(iterations):
        step()
    sync()
    return batch * iterations / (time.perf_counter() - start)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--backbone", default="resnet18")
    p.add_argument("--batch", type=int, default=8)
    p.add_argument("--size", type=parse_size, default=(128, 96), help="HxW (multiples of 32), default 128x96")
    p.add_argument("--deconv", type=int, default=256, help="deconv channels (256 in the paper)")
    p.add_argument("--iterations", type=int, default=3, help="timed steps per round")
    p.add_argument("--warmup", type=int, default=1, help="untimed iterations before the first round")
    p.add_argument("--rounds", type=int, default=3, help="alternating timing rounds; the best round counts")
    p.add_argument("--precision", default="auto", choices=["auto", "fp32", "bf16"],
                   help="bf16: bf16 autocast; auto: as the trainer chooses (default)")
    p.add_argument("--channels-last", default="auto", choices=sorted(LAYOUTS), help="memory format (default auto)")
    p.add_argument("--threads", type=int, default=1,
                   help="torch CPU threads (0: torch's default); 1 keeps a shared machine from oversubscribing")
    p.add_argument("--device", default="cpu", help="cpu or cuda")
    args = p.parse_args()
    if args.threads:
        torch.set_num_threads(args.threads)
    device = torch.device(args.device)
    h, w = args.size
    choice = choose_precision(args.precision, LAYOUTS[args.channels_last], device, args.backbone, (h, w))
    bf16 = choice.precision == "bf16"
    fmt = torch.channels_last if choice.channels_last else torch.contiguous_format
    cfg = ModelConfig(backbone=args.backbone, input_height=h, input_width=w, deconv_channels=args.deconv)
    torch.manual_seed(0)
    model = PedRecNet(cfg).to(device, memory_format=fmt).train()
    backbone = build_backbone(args.backbone).to(device, memory_format=fmt).train()
    loss_fn = PedRecLoss.from_config(cfg).to(device)
    images = torch.randn(args.batch, 3, h, w, device=device).to(memory_format=fmt)
    batch = full_batch(args.batch, device)

    def autocast() -> torch.autocast:
        return torch.autocast(device.type, dtype=torch.bfloat16, enabled=bf16)

    def train_model() -> None:
        model.zero_grad(set_to_none=True)
        with autocast():
            out = model(images)
        loss_fn(out, batch)[0].backward()

    def train_backbone() -> None:
        backbone.zero_grad(set_to_none=True)
        with autocast():
            f = backbone(images)
        f.float().mean().backward()

    def infer(module: torch.nn.Module) -> Callable[[], None]:
        def run() -> None:
            with torch.no_grad(), autocast():
                module(images)

        return run

    result: dict[str, object] = {
        "backbone": args.backbone,
        "batch": args.batch,
        "size": f"{h}x{w}",
        "deconv_channels": args.deconv,
        "iterations": args.iterations,
        "rounds": args.rounds,
        "pedrecnet_params": count_parameters(model),
        "backbone_params": count_parameters(backbone),
    }
    # Alternate the two in rounds and keep each one's best round: on a shared machine a burst of load
    # then hits both alike instead of biasing the ratio.
    best = dict.fromkeys(
        ("pedrecnet_train_sps", "backbone_train_sps", "pedrecnet_infer_sps", "backbone_infer_sps"), 0.0
    )
    for r in range(args.rounds):
        warm = args.warmup if r == 0 else 0
        model.train()
        backbone.train()
        for key, fn in (("pedrecnet_train_sps", train_model), ("backbone_train_sps", train_backbone)):
            best[key] = max(best[key], samples_per_s(fn, args.batch, args.iterations, warm, device))
        model.eval()
        backbone.eval()
        for key, fn in (("pedrecnet_infer_sps", infer(model)), ("backbone_infer_sps", infer(backbone))):
            best[key] = max(best[key], samples_per_s(fn, args.batch, args.iterations, warm, device))
    result.update(best)
    result["ratio"] = best["pedrecnet_train_sps"] / best["backbone_train_sps"]
    for key in ("pedrecnet_train_sps", "backbone_train_sps", "ratio", "pedrecnet_infer_sps", "backbone_infer_sps"):
        result[key] = round(float(result[key]), 3)
    result["precision_choice"] = choice.reason
    result["precision_probe"] = choice.measured
    result["env"] = environment_facts(choice.precision, choice.channels_last, str(device))
    print(json.dumps(result))


if __name__ == "__main__":
    main()
