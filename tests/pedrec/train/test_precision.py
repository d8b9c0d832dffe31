"""`precision: auto` / `channels_last: auto` (pedrec.train.precision), its cache, and where the trainer records it."""

from __future__ import annotations

import json
import warnings

import pytest
import torch

from pedrec import machine
from pedrec.train import precision as P
from pedrec.train.eta import RunClock, format_duration
from pedrec.train.trainer import train


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("PEDREC_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.setattr(P, "_warned", set())
    return tmp_path / "cache" / "precision.json"


@pytest.fixture
def fake_probe(monkeypatch, cache):
    """Replace the measurement by fixed figures; records which variants were asked for."""
    calls: list[list[str]] = []

    def install(figures: dict[str, float], native: bool):
        monkeypatch.setattr(machine, "cpu_bf16_supported", lambda: native)

        def probe(variants, *args, **kwargs):
            calls.append(list(variants))
            return {v: figures[v] for v in variants}

        monkeypatch.setattr(P, "probe_speed", probe)
        return calls

    return install


AMX_LIKE = {"fp32": 20.0, "fp32_channels_last": 22.0, "bf16": 30.0, "bf16_channels_last": 45.0}
AVX2_LIKE = {"fp32": 40.7, "fp32_channels_last": 38.0, "bf16": 1.9, "bf16_channels_last": 2.1}


def test_auto_is_fp32_without_native_bf16(fake_probe):
    calls = fake_probe(AVX2_LIKE, native=False)
    c = P.choose_precision("auto", "auto", "cpu", "resnet18", (64, 32))
    assert (c.precision, c.channels_last) == ("fp32", False)  # NCHW measured faster here
    assert calls == [["fp32", "fp32_channels_last"]]  # bf16 is not even measured without native support
    assert "no native bf16" in c.reason and c.cpu["bf16_supported"] is False
    assert c.measured == {"fp32": 40.7, "fp32_channels_last": 38.0} and c.probe["cached"] is False


def test_auto_is_bf16_where_native_and_faster(fake_probe):
    calls = fake_probe(AMX_LIKE, native=True)
    c = P.choose_precision("auto", "auto", "cpu", "resnet18", (64, 32))
    assert (c.precision, c.channels_last) == ("bf16", True)
    assert sorted(calls[0]) == sorted(AMX_LIKE)
    assert "bf16 measured 2.05x fp32" in c.reason


def test_native_bf16_measured_slower_stays_fp32(fake_probe):
    fake_probe({**AVX2_LIKE}, native=True)  # e.g. AVX512 without bf16 instructions: oneDNN emulates bf16
    c = P.choose_precision("auto", True, "cpu", "resnet18", (64, 32))
    assert (c.precision, c.channels_last) == ("fp32", True)
    assert "bf16 measured 0.06x fp32" in c.reason


def test_auto_on_cuda_is_amp_without_probing(fake_probe):
    calls = fake_probe(AMX_LIKE, native=True)
    c = P.choose_precision("auto", "auto", torch.device("cuda", 0), "resnet50", (256, 192))
    assert (c.precision, c.channels_last, c.device) == ("amp", True, "cuda") and calls == []
    assert P.choose_precision("bf16", False, "cuda").precision == "bf16"  # explicit still wins on CUDA


def test_explicit_settings_override_auto(fake_probe):
    calls = fake_probe(AMX_LIKE, native=True)
    c = P.choose_precision("fp32", False, "cpu", "resnet18", (64, 32))
    assert (c.precision, c.channels_last, c.measured) == ("fp32", False, {}) and calls == []
    fake_probe(AVX2_LIKE, native=False)
    with pytest.warns(UserWarning, match=r"bf16 2\.1 vs fp32 38\.0 samples/s"):
        c = P.choose_precision("bf16", True, "cpu", "resnet18", (64, 32))
    assert (c.precision, c.channels_last, c.requested) == ("bf16", True, "bf16")
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # once: the second run of the same setting stays quiet (and is cached)
        P.choose_precision("bf16", True, "cpu", "resnet18", (64, 32))
    with pytest.raises(ValueError, match="precision: must be one of"):
        P.choose_precision("fp16")


def test_cache_per_machine_and_torch_version_and_corrupt_file(fake_probe, cache, monkeypatch):
    calls = fake_probe(AVX2_LIKE, native=False)
    first = P.choose_precision("auto", "auto", "cpu", "resnet18", (64, 32))
    assert len(calls) == 1 and cache.exists()
    entries = json.loads(cache.read_text())["entries"]
    (key,) = entries
    assert "AVX2" in key and torch.__version__ in key and "resnet18" in key and "64x32" in key
    again = P.choose_precision("auto", "auto", "cpu", "resnet18", (64, 32))
    assert len(calls) == 1 and again.probe["cached"] and again.measured == first.measured
    P.choose_precision("auto", "auto", "cpu", "resnet18", (96, 64))  # another input size: measured again
    monkeypatch.setattr(torch, "__version__", "9.9.9")  # another torch: measured again
    P.choose_precision("auto", "auto", "cpu", "resnet18", (64, 32))
    assert len(calls) == 3 and len(json.loads(cache.read_text())["entries"]) == 3
    cache.write_text('{"version": 1, "entries": ')  # e.g. a disk that filled up under another writer
    with pytest.warns(UserWarning, match="unreadable precision cache"):
        P.choose_precision("auto", "auto", "cpu", "resnet18", (64, 32))
    assert len(calls) == 4 and len(json.loads(cache.read_text())["entries"]) == 1  # rebuilt


@pytest.mark.slow
def test_probe_measures_and_leaves_the_rng_alone():
    state = torch.get_rng_state()
    figures = P.probe_speed(["fp32", "fp32_channels_last"], "resnet18", (32, 32), batch=2, budget_s=0.1)
    assert set(figures) == {"fp32", "fp32_channels_last"} and min(figures.values()) > 0
    assert torch.equal(state, torch.get_rng_state())


@pytest.mark.slow
def test_trainer_records_the_choice_and_prints_speed_and_eta(tiny_config, tmp_path, cache):
    """Real probe on this CPU: auto trains in fp32 unless the CPU has native bf16 that measured faster."""
    lines: list[str] = []
    cfg = tiny_config(precision="auto", channels_last="auto", tensorboard=True, data={"val": []})
    train(cfg, tmp_path / "run", log=lines.append)
    extra = torch.load(tmp_path / "run" / "last.pt", weights_only=True)["extra"]
    rec = extra["precision"]
    m = rec["measured"]
    assert rec["requested"] == "auto" and rec["requested_channels_last"] == "auto" and rec["device"] == "cpu"
    if not machine.cpu_bf16_supported():
        assert rec["precision"] == "fp32" and set(m) == {"fp32", "fp32_channels_last"}
    else:
        fast = max(m["bf16"], m["bf16_channels_last"]) >= P.MARGIN * max(m["fp32"], m["fp32_channels_last"])
        assert rec["precision"] == ("bf16" if fast else "fp32")
    compute = "bf16" if rec["precision"] == "bf16" else "fp32"
    assert rec["channels_last"] == (m[f"{compute}_channels_last"] >= P.MARGIN * m[compute])
    assert rec["cpu"]["capability"] == machine.cpu_capability() and rec["probe"]["input"] == "64x32"
    text = (tmp_path / "run" / "protocol.md").read_text()
    assert f"| precision | {rec['precision']} |" in text and f"| precision choice | {rec['reason']} |" in text
    assert "| precision probe | fp32 " in text and "samples/s (resnet18 64x32, batch 4" in text
    assert any(line.startswith(f"precision {rec['precision']}, channels_last") for line in lines)
    speed = [line for line in lines if line.startswith("speed: ")]
    assert len(speed) == 1 and "samples/s" in speed[0] and "ETA for the whole run: 0:00:" in speed[0]
    assert "of 4 steps left" in speed[0]  # 2 epochs x 2 steps
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    acc = EventAccumulator(str(tmp_path / "run" / "tensorboard"))
    acc.Reload()
    assert "precision_probe/fp32_samples_per_s" in acc.Tags()["scalars"]
    assert acc.Scalars("precision_probe/fp32_samples_per_s")[0].value == pytest.approx(m["fp32"], rel=1e-4)


def test_run_clock_reports_once_early():
    t = [0.0]
    clock = RunClock(steps_left=1000, samples_per_step=32, report_after_s=10.0, clock=lambda: t[0])
    t[0] = 5.0
    assert clock.step() is None  # the first step (start-up) is not counted
    for _ in range(4):
        t[0] += 2.0
        assert clock.step() is None
    t[0] += 2.0
    line = clock.step()  # 5 steps in 10 s after the first: 2 s/step, 994 steps left
    assert line == ("speed: 16.0 samples/s (2.00 s/step over 5 steps); ETA for the whole run: 0:33:08 "
                    "(994 of 1000 steps left, validation not included)")
    assert clock.step() is None and clock.pending() is None
    short = RunClock(steps_left=4, samples_per_step=2, clock=lambda: t[0])
    short.step()
    assert short.pending().startswith("speed: ")
    assert format_duration(3 * 86400 + 3723.4) == "3d 1:02:03"
