"""Facts about the machine a run or a benchmark executes on: CPU model and capability, native bf16, threads,
torch version, GPU.

Used by the precision choice of the trainer (:mod:`pedrec.train.precision`) and by every script in bench/, so that
each figure comes with the machine it was measured on. torch is imported only inside the functions (and is
optional), so simgen's benchmarks can call this too.
"""

from __future__ import annotations

import os
import platform
import sys
from typing import Any


def cpu_model() -> str:
    """The CPU's model name (/proc/cpuinfo on Linux), else what `platform` knows."""
    try:
        with open("/proc/cpuinfo", encoding="utf-8", errors="replace") as f:
            for line in f:
                if line.lower().startswith(("model name", "hardware")):
                    name = line.partition(":")[2].strip()
                    if name:
                        return name
    except OSError:
        pass
    return platform.processor() or platform.machine() or "unknown"


def cpu_capability() -> str:
    """torch's vector ISA level for its CPU kernels ("AVX2", "AVX512", "DEFAULT", ...)."""
    import torch

    return str(torch.backends.cpu.get_cpu_capability())


def cpu_bf16_supported() -> bool:
    """True where oneDNN runs bf16 kernels on this CPU (AVX512-BF16/AMX on x86; bf16 extensions on Arm).

    On AVX512 CPUs without bf16 instructions oneDNN emulates bf16 and this is still True, so
    :func:`pedrec.train.precision.choose_precision` confirms it with a measurement.
    """
    import torch

    try:
        return bool(torch.ops.mkldnn._is_mkldnn_bf16_supported())
    except (AttributeError, RuntimeError):
        return False


def cpu_isa_flags() -> dict[str, bool]:
    """The bf16-related ISA flags torch reports (private torch.cpu helpers; missing ones are left out)."""
    import torch

    out = {}
    for name in ("avx2", "avx512", "avx512_bf16", "amx_tile", "vnni"):
        fn = getattr(torch.cpu, f"_is_{name}_supported", None)
        if fn is not None:
            try:
                out[name] = bool(fn())
            except RuntimeError:
                pass
    return out


def gpu_name(device: Any = None) -> str | None:
    """The CUDA device's name, or None without CUDA (or without torch)."""
    try:
        import torch
    except ImportError:
        return None
    if not torch.cuda.is_available():
        return None
    return torch.cuda.get_device_name(device)


def environment_facts(precision: str | None = None, channels_last: bool | None = None,
                      device: str | None = None) -> dict[str, Any]:
    """One flat dict for a benchmark's JSON: cpu, cpu_capability, cpu_bf16_supported, cpu_count, threads,
    torch, gpu, python, and the precision/channels_last/device the caller chose (None where not applicable)."""
    facts: dict[str, Any] = {"cpu": cpu_model(), "cpu_count": os.cpu_count(), "python": sys.version.split()[0]}
    try:
        import torch
    except ImportError:
        facts.update(cpu_capability=None, cpu_bf16_supported=None, threads=None, torch=None, gpu=None)
    else:
        facts.update(cpu_capability=cpu_capability(), cpu_bf16_supported=cpu_bf16_supported(),
                     threads=torch.get_num_threads(), torch=torch.__version__, gpu=gpu_name())
    facts.update(precision=precision, channels_last=channels_last, device=device)
    return facts
