"""The precision and memory format a training run computes in: `precision: auto` and `channels_last: auto`.

* CUDA: `auto` is AMP (fp16 autocast + grad scaling), with channels_last (not measured).
* CPU: `auto` is bf16 autocast only where the CPU computes bf16 natively: oneDNN must have bf16 kernels for it
  (:func:`pedrec.machine.cpu_bf16_supported`) and a probe of the configured backbone (forward + backward on a
  small random batch, about a second) must measure bf16 at least ``MARGIN`` times faster than fp32. Otherwise fp32.
  channels_last is kept only where the probe measured it ``MARGIN`` times faster than the default (NCHW) layout.
* An explicit `fp32 | bf16 | amp` (or `channels_last: true | false`) wins. An explicit bf16 (or amp, which runs
  bf16 on a CPU) measured slower than fp32 warns once, with both figures.

The probe's figures are cached per machine and torch version (key: CPU model and capability, torch version,
backbone, input size, probe batch, threads) in ``~/.cache/pedrec/precision.json`` (``$PEDREC_CACHE_DIR`` or
``$XDG_CACHE_HOME/pedrec`` move the folder); delete the file to measure again.
"""

from __future__ import annotations

import dataclasses
import json
import os
import time
import warnings
from collections.abc import Sequence
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

from pedrec import machine
from pedrec.atomic import atomic_write

PRECISIONS: tuple[str, ...] = ("auto", "fp32", "bf16", "amp")
#: A choice other than plain fp32 / NCHW must measure at least this much faster (probe noise is a few percent).
MARGIN = 1.05
PROBE_BATCH = 4
PROBE_ROUNDS = 2
CACHE_VERSION = 1
_warned: set[str] = set()


@dataclasses.dataclass
class PrecisionChoice:
    """What a run computes in and why.

    precision: fp32 | bf16 | amp (amp on a CPU runs bf16 autocast). measured: probe samples/s per variant
    ("fp32", "fp32_channels_last", "bf16", "bf16_channels_last"); empty where nothing was measured.
    probe: the probe's settings (backbone, input, batch, threads, seconds, cached, key).
    """

    precision: str
    channels_last: bool
    requested: str
    requested_channels_last: bool | str
    device: str
    reason: str
    measured: dict[str, float] = dataclasses.field(default_factory=dict)
    probe: dict[str, Any] = dataclasses.field(default_factory=dict)
    cpu: dict[str, Any] = dataclasses.field(default_factory=dict)

    def as_dict(self) -> dict[str, Any]:
        """Plain containers (for the checkpoint, JSON and TensorBoard)."""
        return dataclasses.asdict(self)

    def summary(self) -> str:
        """One line: `precision fp32, channels_last no (auto: ...)`."""
        return (f"precision {self.precision}, channels_last {'yes' if self.channels_last else 'no'} "
                f"({self.reason})")

    def figures(self) -> str:
        """The probe's figures in one line, or "-"."""
        if not self.measured:
            return "-"
        p = self.probe
        threads = p.get("threads")
        where = (f"{p.get('backbone')} {p.get('input')}, batch {p.get('batch')}, {threads} thread"
                 f"{'s' if threads != 1 else ''}, {'cached' if p.get('cached') else 'measured now'}")
        return ", ".join(f"{k} {v:.1f}" for k, v in self.measured.items()) + f" samples/s ({where})"


def variant_name(precision: str, channels_last: bool) -> str:
    return precision + ("_channels_last" if channels_last else "")


def cache_path() -> Path:
    """Where the probe's figures are cached (see the module doc)."""
    if os.environ.get("PEDREC_CACHE_DIR"):
        folder = Path(os.environ["PEDREC_CACHE_DIR"])
    elif os.environ.get("XDG_CACHE_HOME"):
        folder = Path(os.environ["XDG_CACHE_HOME"]) / "pedrec"
    else:
        folder = Path.home() / ".cache" / "pedrec"
    return folder / "precision.json"


def _read_cache(path: Path, warn: bool = True) -> dict[str, Any]:
    if not path.exists():
        return {}
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
        if not isinstance(data, dict) or data.get("version") != CACHE_VERSION or not isinstance(
                data.get("entries"), dict):
            raise ValueError(f"expected {{'version': {CACHE_VERSION}, 'entries': {{...}}}}")
        return data["entries"]
    except (OSError, ValueError) as exc:  # json.JSONDecodeError is a ValueError
        if warn:
            warnings.warn(f"{path}: unreadable precision cache ({exc}); measuring again and rewriting it",
                          stacklevel=3)
        return {}


def _write_cache(path: Path, entries: dict[str, Any]) -> None:
    try:
        atomic_write(path, json.dumps({"version": CACHE_VERSION, "entries": entries}, indent=1, sort_keys=True) + "\n")
    except OSError as exc:
        warnings.warn(f"{path}: cannot write the precision cache ({exc}); the probe will run again", stacklevel=3)


def probe_speed(variants: Sequence[str], backbone: str, input_size: tuple[int, int], batch: int = PROBE_BATCH,
                budget_s: float = 1.0, rounds: int = PROBE_ROUNDS) -> dict[str, float]:
    """Forward + backward samples/s of `backbone` (random weights, train mode) on the CPU per variant.

    The variants alternate over `rounds` rounds (load from other processes then hits all alike) and each keeps its
    best round. A variant whose warm-up step alone overruns its share of the budget is timed once more and not
    again. Global RNG states are left untouched.
    """
    import torch

    from pedrec.nn.backbones import build_backbone

    h, w = input_size
    share = budget_s / max(1, rounds * len(variants))
    best = dict.fromkeys(variants, 0.0)
    slow: set[str] = set()
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(0)
        model = build_backbone(backbone).train()
        images = torch.randn(batch, 3, h, w)
        for r in range(rounds):
            for v in variants:
                if v in slow:
                    continue
                cl = v.endswith("_channels_last")
                fmt = torch.channels_last if cl else torch.contiguous_format
                model.to(memory_format=fmt)
                x = images.contiguous(memory_format=fmt)
                bf16 = v.startswith("bf16")

                def step(x=x, bf16=bf16) -> None:
                    model.zero_grad(set_to_none=True)
                    with torch.autocast("cpu", dtype=torch.bfloat16, enabled=bf16):
                        out = model(x)
                    out.float().mean().backward()

                if r == 0:
                    t0 = time.perf_counter()
                    step()
                    if time.perf_counter() - t0 > share:
                        slow.add(v)
                n, t0 = 0, time.perf_counter()
                while n < 1 or time.perf_counter() - t0 < share:
                    step()
                    n += 1
                    if v in slow:
                        break
                best[v] = max(best[v], batch * n / (time.perf_counter() - t0))
    return {v: round(best[v], 2) for v in variants}


def choose_precision(precision: str = "auto", channels_last: bool | str = "auto", device: Any = "cpu",
                     backbone: str = "resnet18", input_size: tuple[int, int] = (128, 96), *,
                     budget_s: float = 1.0, use_cache: bool = True) -> PrecisionChoice:
    """Resolve `precision` (auto | fp32 | bf16 | amp) and `channels_last` (auto | True | False) for `device`.

    On a CPU this reads the probe's cached figures or measures them (:func:`probe_speed`, ~`budget_s` seconds) with
    torch's current thread count, which should be the one the run trains with. See the module doc for the rules.
    """
    import torch

    if precision not in PRECISIONS:
        raise ValueError(f"precision: must be one of {list(PRECISIONS)}, got {precision!r}")
    if channels_last not in (True, False, "auto"):
        raise ValueError(f"channels_last: must be true, false or auto, got {channels_last!r}")
    dev = torch.device(device)
    base = dict(requested=precision, requested_channels_last=channels_last, device=dev.type)
    if dev.type != "cpu":
        if dev.type == "cuda":
            prec = "amp" if precision == "auto" else precision
            why = "auto on CUDA: fp16 autocast + grad scaling" if precision == "auto" else "set in the config"
        else:  # no probe for other accelerators
            prec = "fp32" if precision == "auto" else precision
            why = f"auto on {dev.type}: fp32" if precision == "auto" else "set in the config"
        cl = (dev.type == "cuda") if channels_last == "auto" else bool(channels_last)
        return PrecisionChoice(prec, cl, reason=why, **base)

    bf16_ok = machine.cpu_bf16_supported()
    cpu = {"model": machine.cpu_model(), "capability": machine.cpu_capability(), "bf16_supported": bf16_ok,
           **machine.cpu_isa_flags()}
    if precision == "auto":
        candidates = ["fp32", "bf16"] if bf16_ok else ["fp32"]
    else:
        candidates = ["fp32"] if precision == "fp32" else ["fp32", "bf16"]  # fp32 too: warn if bf16 is slower
    layouts = [False, True] if channels_last == "auto" else [bool(channels_last)]
    variants = [variant_name(p, c) for p in candidates for c in layouts]
    measured: dict[str, float] = {}
    probe: dict[str, Any] = {}
    if len(variants) > 1:
        measured, probe = _measure_cached(variants, backbone, input_size, cpu, budget_s, use_cache)

    def best(p: str) -> float:
        return max(measured[variant_name(p, c)] for c in layouts)

    reasons = []
    if precision != "auto":
        prec = precision
        reasons.append(f"precision {precision} set in the config")
    elif not bf16_ok:
        prec = "fp32"
        reasons.append(f"auto: no native bf16 on this CPU (capability {cpu['capability']}, oneDNN bf16 kernels: no)")
    elif best("bf16") >= MARGIN * best("fp32"):
        prec = "bf16"
        reasons.append(f"auto: bf16 measured {best('bf16') / best('fp32'):.2f}x fp32")
    else:
        prec = "fp32"
        reasons.append(f"auto: oneDNN has bf16 kernels but bf16 measured {best('bf16') / best('fp32'):.2f}x fp32")
    compute = "bf16" if prec in ("bf16", "amp") else "fp32"
    if channels_last != "auto":
        cl = bool(channels_last)
        reasons.append("channels_last set in the config")
    else:
        ratio = measured[variant_name(compute, True)] / measured[variant_name(compute, False)]
        cl = ratio >= MARGIN
        reasons.append(f"channels_last measured {ratio:.2f}x NCHW in {compute}")
    choice = PrecisionChoice(prec, cl, reason="; ".join(reasons), measured=measured, probe=probe, cpu=cpu, **base)
    if compute == "bf16" and precision != "auto":
        fast_bf16, fast_fp32 = measured[variant_name("bf16", cl)], best("fp32")
        key = probe.get("key", "")
        if fast_bf16 < fast_fp32 and key not in _warned:
            _warned.add(key)
            warnings.warn(f"precision {precision} runs bf16 autocast, which measured slower than fp32 on this CPU "
                          f"({cpu['model']}, {cpu['capability']}): bf16 {fast_bf16:.1f} vs fp32 {fast_fp32:.1f} "
                          f"samples/s ({backbone} {input_size[0]}x{input_size[1]}); `precision: auto` would choose "
                          "fp32", stacklevel=2)
    return choice


def _measure_cached(variants: list[str], backbone: str, input_size: tuple[int, int], cpu: dict[str, Any],
                    budget_s: float, use_cache: bool) -> tuple[dict[str, float], dict[str, Any]]:
    import torch

    threads = torch.get_num_threads()
    h, w = input_size
    key = " | ".join([cpu["model"], f"capability {cpu['capability']}", f"torch {torch.__version__}", backbone,
                      f"{h}x{w}", f"batch {PROBE_BATCH}", f"threads {threads}"])
    probe = {"backbone": backbone, "input": f"{h}x{w}", "batch": PROBE_BATCH, "threads": threads, "key": key}
    path = cache_path()
    entries = _read_cache(path) if use_cache else {}
    entry = entries.get(key)
    if isinstance(entry, dict) and isinstance(entry.get("measured"), dict) and all(
            isinstance(entry["measured"].get(v), (int, float)) and entry["measured"][v] > 0 for v in variants):
        return ({v: float(entry["measured"][v]) for v in variants},
                {**probe, "seconds": entry.get("seconds"), "cached": True, "created": entry.get("created")})
    t0 = time.perf_counter()
    measured = probe_speed(variants, backbone, input_size, PROBE_BATCH, budget_s)
    seconds = round(time.perf_counter() - t0, 2)
    created = datetime.now(timezone.utc).isoformat(timespec="seconds")
    if use_cache:
        entries = {**entries, **_read_cache(path, warn=False)}  # another process may have added entries
        old = entries.get(key, {}).get("measured", {}) if isinstance(entries.get(key), dict) else {}
        entries[key] = {"measured": {**old, **measured}, "seconds": seconds, "created": created}
        _write_cache(path, entries)
    return measured, {**probe, "seconds": seconds, "cached": False, "created": created}
