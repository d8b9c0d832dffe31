"""Fuzzing the BVH and ASF/AMC readers with mutations of real files: MocapParseError is the only error raised."""

from __future__ import annotations

import os

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from simgen.mocap.amc import parse_amc, parse_asf
from simgen.mocap.bvh import decode_text, parse_bvh
from simgen.mocap.errors import MocapParseError

# FUZZ_N=3000 runs a longer, randomised campaign by hand; the default is 200 fixed examples per reader
_N = os.environ.get("FUZZ_N")
FUZZ = settings(
    max_examples=int(_N or 200),
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
    derandomize=not _N,
    database=None,
)
TOKENS = ["{", "}", "ROOT", "JOINT", "End", "Site", "OFFSET", "CHANNELS", "3", "6", "Xrotation", "Yposition",
          "MOTION", "Frames:", "Frame", "Time:", "0", "-1", "1e400", "nan", "inf", "1e308", "x", ":bonedata",
          "begin", "end", "dof", "rx", "limits", "(-10", "10)", "root", "lfemur", "ltibia", ":hierarchy",
          "axis", "XYZ", "length", "direction", ":DEGREES", "\t", "\r", "\x00", "²", "-0"]  # fmt: skip


@pytest.fixture(scope="module")
def small_bvh(shared_data) -> bytes:
    """The SNU 19-joint run cut to 4 frames (CRLF line ends kept)."""
    raw = (shared_data / "cmu_mocap/snu_30fps_19joint/16_36_run_jog.bvh").read_bytes()
    head, motion = raw.split(b"MOTION", 1)
    lines = motion.split(b"\n")
    return head + b"MOTION" + b"\n".join([lines[0], b"Frames:\t4", *lines[2:7]]) + b"\n"


@pytest.fixture(scope="module")
def asf_bytes(shared_data) -> bytes:
    return (shared_data / "cmu_mocap/asf_amc/01.asf").read_bytes()


@pytest.fixture(scope="module")
def amc_bytes(shared_data) -> bytes:
    lines = (shared_data / "cmu_mocap/asf_amc/01_01.amc").read_bytes().split(b"\n")
    end = next(i for i, ln in enumerate(lines) if ln.strip() == b"4")
    return b"\n".join(lines[:end]) + b"\n"


@st.composite
def mutated(draw, base: bytes) -> bytes:
    b = bytearray(base)
    for _ in range(draw(st.integers(1, 3))):
        kind = draw(st.sampled_from(["truncate", "flip", "swap", "insert", "delete", "duplicate", "token"]))
        if kind == "truncate":
            b = b[: draw(st.integers(0, len(b)))]
        elif kind == "flip" and b:
            i = draw(st.integers(0, len(b) - 1))
            b[i] = draw(st.integers(0, 255))
        elif kind in ("swap", "token"):
            toks = bytes(b).split(b" ")
            if len(toks) > 1:
                i = draw(st.integers(0, len(toks) - 1))
                if kind == "swap":
                    j = draw(st.integers(0, len(toks) - 1))
                    toks[i], toks[j] = toks[j], toks[i]
                else:
                    toks[i] = draw(st.sampled_from(TOKENS)).encode()
                b = bytearray(b" ".join(toks))
        else:
            lines = bytes(b).split(b"\n")
            i = draw(st.integers(0, len(lines)))
            if kind == "insert":
                words = draw(st.lists(st.sampled_from(TOKENS) | st.text(max_size=8), max_size=6))
                lines.insert(i, " ".join(words).encode("utf-8", "surrogatepass"))
            elif kind == "delete" and i < len(lines):
                del lines[i]
            elif i < len(lines):
                lines.insert(i, lines[i])
            b = bytearray(b"\n".join(lines))
    return bytes(b)


def _only_parse_errors(fn) -> None:
    try:
        fn()
    except MocapParseError as e:
        assert str(e).startswith(f"{e.path}:{e.line}: ") and e.line >= 1


def test_fuzz_bvh(small_bvh):
    assert parse_bvh(decode_text(small_bvh, "s.bvh"), "s.bvh").num_frames == 4

    @FUZZ
    @given(data=mutated(small_bvh))
    def run(data: bytes) -> None:
        _only_parse_errors(lambda: parse_bvh(decode_text(data, "f.bvh"), "f.bvh"))

    run()


def test_fuzz_asf(asf_bytes, amc_bytes):
    amc_text = decode_text(amc_bytes, "a.amc")

    @FUZZ
    @given(data=mutated(asf_bytes))
    def run(data: bytes) -> None:
        def go():
            sk = parse_asf(decode_text(data, "f.asf"), "f.asf")
            parse_amc(amc_text, sk, "a.amc")  # the intact motion on a mutated skeleton

        _only_parse_errors(go)

    run()


def test_fuzz_amc(asf_bytes, amc_bytes):
    sk = parse_asf(decode_text(asf_bytes, "s.asf"), "s.asf")
    assert parse_amc(decode_text(amc_bytes, "a.amc"), sk, "a.amc").num_frames == 3

    @FUZZ
    @given(data=mutated(amc_bytes))
    def run(data: bytes) -> None:
        _only_parse_errors(lambda: parse_amc(decode_text(data, "f.amc"), sk, "f.amc"))

    run()
