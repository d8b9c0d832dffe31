"""Training throughput in one run: full step with loading, the same step on pre-loaded tensors, the loader alone.

    .venv/bin/python bench/train_throughput.py [--data DIR] [--device cpu|cuda] [--batch 32] ...

Prints one JSON line with `train_sps`, `model_only_sps`, `loader_sps` (samples/s), the two ratios that
docs/benchmarks.md targets (train_sps / model_only_sps >= 0.9 and loader_sps >= 2 * model_only_sps) and `env`
(CPU, capability, precision, threads, torch, GPU). Precision and channels_last default to `auto`, chosen as the
trainer chooses them (pedrec.train.precision). The defaults take well under a minute on 2 CPU cores; raise
--steps for steadier figures.
Without --data it writes a small synthetic PedRec dataset (pedrec.dataset.testing, 640x480 frames) to a
temporary folder, smaller than one epoch, so the timed epochs read from the workers' crop cache (steady state
of a long run); `loader_cold_sps` is the first epoch (worker start, HDF5 reads, full-image decode).
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

import torch


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--data", help="a PedRec dataset directory (default: a synthetic one)")
    p.add_argument("--device", default="cpu")
    p.add_argument("--backbone", default="resnet18")
    p.add_argument("--height", type=int, default=128)
    p.add_argument("--width", type=int, default=96)
    p.add_argument("--deconv-channels", type=int, default=64, help="as configs/quick_cpu.yaml")
    p.add_argument("--batch", type=int, default=16)
    p.add_argument("--workers", type=int, default=0, help="loader workers (0: load in this process, as quick_cpu)")
    p.add_argument("--threads", type=int, default=2, help="torch threads (0: torch's default); as quick_cpu on 2 cores")
    p.add_argument("--precision", default="auto", choices=["auto", "fp32", "bf16", "amp"])
    p.add_argument("--channels-last", default="auto", choices=["auto", "on", "off"], help="memory format")
    p.add_argument("--steps", type=int, default=6, help="timed steps per measurement")
    p.add_argument("--warmup", type=int, default=2)
    p.add_argument("--cache-crops", type=int, default=100000, help="data.cache_crops (0: off)")
    args = p.parse_args()
    if args.threads:
        torch.set_num_threads(args.threads)

    from pedrec.machine import environment_facts
    from pedrec.nn import ModelConfig, PedRecLoss, build_model
    from pedrec.nn.losses import BATCH_SHAPES
    from pedrec.train.config import AugmentSettings, DataConfig, DatasetConfig
    from pedrec.train.data import build_train_data
    from pedrec.train.optim import build_optimizer
    from pedrec.train.precision import choose_precision
    from pedrec.train.trainer import TrainModule, autocast_factory, to_device

    tmp = None
    data_dir = args.data
    if data_dir is None:
        from pedrec.dataset.testing import make_dataset

        tmp = tempfile.TemporaryDirectory()
        data_dir = str(make_dataset(Path(tmp.name) / "ds", frames=32, persons_per_frame=3, shards=2, width=640,
                                    height=480, seed=0))
    device = torch.device(args.device)
    layout = {"auto": "auto", "on": True, "off": False}[args.channels_last]
    choice = choose_precision(args.precision, layout, device, args.backbone, (args.height, args.width))
    channels_last = choice.channels_last
    n_batches = args.warmup + args.steps
    cfg = DataConfig(train=[DatasetConfig(path=data_dir, name="bench")], epoch_size=n_batches * args.batch,
                     batch_size=args.batch, workers=args.workers, prefetch_factor=8,
                     cache_crops=args.cache_crops)
    size = (args.height, args.width)
    data = build_train_data(cfg, size, AugmentSettings(), seed=0, orientation_frame="camera",
                            pin_memory=device.type == "cuda")
    torch.manual_seed(0)
    mc = ModelConfig(backbone=args.backbone, input_height=args.height, input_width=args.width,
                     deconv_channels=args.deconv_channels, orientation_loss="bins_ce")
    model = build_model(mc).to(device, memory_format=torch.channels_last if channels_last else torch.contiguous_format)
    loss = PedRecLoss.from_config(mc).to(device)
    module = TrainModule(model, loss).train()
    opt = build_optimizer(model, loss.parameters())
    for g in opt.param_groups:
        g["lr"] = 1e-4
    autocast = autocast_factory(choice.precision, device)
    scaler = torch.amp.GradScaler("cuda") if choice.precision == "amp" and device.type == "cuda" else None

    def sync() -> None:
        if device.type == "cuda":
            torch.cuda.synchronize()

    def step(batch) -> None:
        b = to_device(batch, device, channels_last)
        total, _ = module(b["image"], {k: b[k] for k in BATCH_SHAPES}, autocast)
        opt.zero_grad(set_to_none=True)
        if scaler is not None:
            scaler.scale(total).backward()
            scaler.step(opt)
            scaler.update()
        else:
            total.backward()
            opt.step()

    def epoch_iter(epoch: int):
        data.sampler.set_epoch(epoch, [1.0])
        return iter(data.loader)

    # 1) the loader alone: a first (cold) epoch starts the workers and fills the crop cache, then a timed one
    t0 = time.perf_counter()
    n = sum(len(b["image"]) for b in epoch_iter(0))
    loader_cold_sps = n / (time.perf_counter() - t0)
    t0 = time.perf_counter()
    n = sum(len(b["image"]) for b in epoch_iter(1))
    loader_sps = n / (time.perf_counter() - t0)
    # 2) the step on pre-loaded batches
    cached = list(epoch_iter(2))
    for b in cached[: args.warmup]:
        step(b)
    sync()
    t0 = time.perf_counter()
    for b in cached[args.warmup:]:
        step(b)
    sync()
    model_only_sps = args.steps * args.batch / (time.perf_counter() - t0)
    # 3) the full step, loading included
    it = epoch_iter(3)
    for _ in range(args.warmup):
        step(next(it))
    sync()
    t0 = time.perf_counter()
    for b in it:
        step(b)
    sync()
    train_sps = args.steps * args.batch / (time.perf_counter() - t0)
    result = {
        "train_sps": round(train_sps, 2),
        "model_only_sps": round(model_only_sps, 2),
        "loader_sps": round(loader_sps, 2),
        "loader_cold_sps": round(loader_cold_sps, 2),
        "train_over_model_only": round(train_sps / model_only_sps, 3),
        "loader_over_model_only": round(loader_sps / model_only_sps, 3),
        "settings": {"backbone": args.backbone, "input": f"{args.height}x{args.width}", "batch": args.batch,
                     "deconv_channels": args.deconv_channels,
                     "workers": args.workers, "cache_crops": args.cache_crops,
                     "data": args.data or "synthetic 640x480"},
        "precision_choice": choice.reason,
        "precision_probe": choice.measured,
        "env": environment_facts(choice.precision, channels_last, str(device)),
    }
    print(json.dumps(result))
    if tmp is not None:
        tmp.cleanup()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
