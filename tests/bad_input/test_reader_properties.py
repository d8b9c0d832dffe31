"""Property-based tests of the readers: random truncations, wrong types and missing keys in manifest.json, shards,
COCO keypoint files, MEBOW and TUD labels, persons.json and boxes JSON give the project's own one-line error
naming the file (or the file reads), never another exception."""

from __future__ import annotations

import copy
import json
import math
import os
import shutil
from pathlib import Path
from typing import Any

import h5py
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pedrec.boxes import load_boxes
from pedrec.dataset.coco import CocoKeypoints
from pedrec.dataset.mebow import load_mebow_orientations
from pedrec.dataset.reader import DatasetReader
from pedrec.dataset.real_persons import RealPersons
from pedrec.dataset.testing import make_dataset
from pedrec.dataset.tud import TudMultiview
from pedrec.errors import InputError
from tests.bad_input.world import TUD_AL, TUD_CSV, coco_dict, persons_list, write_png

# Bounded and derandomised: the same examples on every run, quick on a loaded 2-core machine.
# PROPS_N=2000 runs a longer, randomised campaign by hand.
_N = os.environ.get("PROPS_N")
PROPS = settings(max_examples=int(_N or 60), deadline=None, derandomize=not _N, database=None,
                 suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])


def assert_project_error(exc: BaseException, *names: str) -> None:
    """The error is one of the project's (InputError, or a plain ValueError / FileNotFoundError raised by a
    reader, not a library's subclass of them), in one line, naming one of `names`."""
    assert isinstance(exc, InputError) or type(exc) in (ValueError, FileNotFoundError), (
        f"{type(exc).__name__} escaped: {exc}")
    text = str(exc)
    assert "\n" not in text.strip(), f"more than one line: {text!r}"
    assert any(n in text for n in names), f"names none of {names}: {text}"


def check_read(read, *names: str) -> Any:
    """Run `read()`: its result, or None after checking that it failed with a project error naming `names`."""
    try:
        return read()
    except Exception as exc:  # noqa: BLE001 - the assertion below is the point
        assert_project_error(exc, *names)
        return None


# --- mutations ----------------------------------------------------------------------------------------------

LEAVES = st.one_of(st.none(), st.booleans(), st.integers(-(10**20), 10**20),
                   st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=6))
VALUES = st.recursive(LEAVES, lambda inner: st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=4), inner,
                                                                                          max_size=3), max_leaves=6)


def _paths(doc: Any, prefix: tuple = ()) -> list[tuple]:
    out = [prefix]
    if isinstance(doc, dict):
        for k, v in doc.items():
            out += _paths(v, prefix + (k,))
    elif isinstance(doc, list):
        for i, v in enumerate(doc):
            out += _paths(v, prefix + (i,))
    return out


def _set(doc: Any, path: tuple, value: Any) -> Any:
    if not path:
        return value
    node = doc
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    return doc


def _delete(doc: Any, path: tuple) -> Any:
    if not path:
        return doc
    node = doc
    for key in path[:-1]:
        node = node[key]
    del node[path[-1]]
    return doc


@st.composite
def mutated_json(draw, base: Any) -> bytes:
    """A valid document with 1-3 nodes replaced by random JSON values, deleted or wrapped in a list; or cut short;
    or with random bytes written into it."""
    mode = draw(st.integers(0, 9))
    text = json.dumps(base)
    if mode == 0:
        return text.encode()[: draw(st.integers(0, len(text) - 1))]
    if mode == 1:
        raw = bytearray(text.encode())
        for _ in range(draw(st.integers(1, 4))):
            raw[draw(st.integers(0, len(raw) - 1))] = draw(st.integers(0, 255))
        return bytes(raw)
    doc = copy.deepcopy(base)
    for _ in range(draw(st.integers(1, 3))):
        path = draw(st.sampled_from(_paths(doc)))
        kind = draw(st.sampled_from(["replace", "replace", "delete", "wrap"]))
        if kind == "replace":
            doc = _set(doc, path, draw(VALUES))
        elif kind == "delete" and path:
            doc = _delete(doc, path)
        else:
            node = doc
            for key in path:
                node = node[key]
            doc = _set(doc, path, [node])
    return json.dumps(doc).encode()  # NaN and Infinity are written as JSON's extensions, as some tools do


@st.composite
def mutated_text(draw, base: str, tokens: list[str]) -> bytes:
    """`base` with lines deleted or duplicated, tokens replaced, cut short or bytes overwritten."""
    lines = base.split("\n")
    for _ in range(draw(st.integers(1, 3))):
        kind = draw(st.sampled_from(["delete", "duplicate", "token", "cut", "byte"]))
        i = draw(st.integers(0, len(lines) - 1)) if lines else 0
        if kind == "delete" and lines:
            del lines[i]
        elif kind == "duplicate" and lines:
            lines.insert(i, lines[i])
        elif kind == "token" and lines:
            words = lines[i].split(",") if "," in lines[i] else lines[i].split(">")
            j = draw(st.integers(0, len(words) - 1))
            words[j] = draw(st.sampled_from(tokens) | st.text(max_size=5))
            lines[i] = ("," if "," in lines[i] else ">").join(words)
        elif kind == "cut":
            joined = "\n".join(lines)
            lines = joined[: draw(st.integers(0, max(len(joined) - 1, 0)))].split("\n")
    raw = bytearray("\n".join(lines).encode("utf-8", "surrogatepass"))
    if raw and draw(st.integers(0, 4)) == 0:
        raw[draw(st.integers(0, len(raw) - 1))] = draw(st.integers(0, 255))
    return bytes(raw)


# --- fixtures -----------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def base(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("props")
    make_dataset(root / "ds", frames=3, persons_per_frame=2, shards=1, width=64, height=48, seed=2)
    for name in ("a.png", "b.png"):
        write_png(root / "coco" / name)
        write_png(root / "real" / "images" / name)
    write_png(root / "tud" / "test" / "00001.png")
    write_png(root / "tud" / "test" / "00002.png")
    return root


def _fresh(base: Path, name: str) -> Path:
    """A scratch copy of base/<name> for one example."""
    dst = base / f"work_{name}"
    if dst.exists():
        shutil.rmtree(dst)
    shutil.copytree(base / name, dst)
    return dst


def _read_all(samples) -> None:
    for i in range(len(samples)):
        s = samples[i]
        assert np.all(np.isfinite(s.bbox)), s.bbox


# --- the readers --------------------------------------------------------------------------------------------

MANIFEST = json.loads(json.dumps({
    "schema_version": "1.0", "generator": {"name": "x", "version": "1"}, "config": {"fps": 30}, "actions": ["walk"],
    "shards": [{"name": "shards/000000.h5", "frames": 3, "records": 6, "sha256": "0" * 64}],
}))


@PROPS
@given(data=mutated_json(MANIFEST))
def test_manifest_reader(base: Path, data: bytes) -> None:
    d = _fresh(base, "ds")
    (d / "manifest.json").write_bytes(data)
    reader = check_read(lambda: DatasetReader(d), "manifest.json", "000000.h5")
    if reader is not None:
        check_read(lambda: [reader.record(i) for i in range(len(reader))], "000000.h5")


@st.composite
def shard_damage(draw) -> list[tuple[str, int, int]]:
    """1-3 byte-level changes to a shard file: (kind, position fraction in 1/1000, value)."""
    return draw(st.lists(st.tuples(st.sampled_from(["cut", "flip", "zero_block", "garbage_block"]),
                                   st.integers(0, 999), st.integers(0, 255)), min_size=1, max_size=3))


@PROPS
@given(damage=shard_damage())
def test_shard_reader_bytes(base: Path, damage: list[tuple[str, int, int]]) -> None:
    d = _fresh(base, "ds")
    shard = d / "shards" / "000000.h5"
    raw = bytearray(shard.read_bytes())
    for kind, where, value in damage:
        if not raw:
            break
        i = where * len(raw) // 1000
        if kind == "cut":
            raw = raw[:i]
        elif kind == "flip":
            raw[i] = value
        else:
            block = bytes([value]) * 512 if kind == "zero_block" else os.urandom(512)
            raw[i: i + 512] = block[: len(raw) - i]
    shard.write_bytes(bytes(raw))

    def read_everything():
        reader = DatasetReader(d)
        for i in range(len(reader)):
            reader.record(i)
            reader.image(i)
        reader.read_field("persons/bbox")

    check_read(read_everything, "000000.h5")


FIELD_VALUES = st.one_of(
    st.just(np.zeros(0, np.float32)), st.just(np.zeros((6, 26, 3), np.float64)), st.just(np.array([b"x"] * 6)),
    st.just(np.full((6, 4), np.nan, np.float32)), st.just(np.arange(6, dtype=np.int64) * 7), st.just(np.float32(3)),
    st.just(np.zeros((3, 3, 3))), st.just(np.ones((6,), bool)))


@PROPS
@given(name=st.sampled_from(["persons/frame", "persons/bbox", "persons/joints_2d", "frames/K", "frames/width",
                             "frames/image", "persons/joint_supported", "frames/scene_id", "persons/action"]),
       value=FIELD_VALUES, delete=st.booleans())
def test_shard_reader_fields(base: Path, name: str, value: np.ndarray, delete: bool) -> None:
    d = _fresh(base, "ds")
    shard = d / "shards" / "000000.h5"
    with h5py.File(shard, "r+") as f:
        del f[name]
        if not delete:
            f.create_dataset(name, data=value)

    def read_everything():
        reader = DatasetReader(d)
        for i in range(len(reader)):
            reader.sample(i).load_image()

    check_read(read_everything, "000000.h5")


@PROPS
@given(data=mutated_json(coco_dict()))
def test_coco_keypoints_reader(base: Path, data: bytes) -> None:
    ann = base / "coco" / "ann.json"
    ann.write_bytes(data)
    ds = check_read(lambda: CocoKeypoints(ann, ann.parent), "ann.json")
    if ds is not None:
        _read_all(ds)


@PROPS
@given(data=mutated_json({"1_10": 45.0, "2_11": 270}))
def test_mebow_reader(base: Path, data: bytes) -> None:
    p = base / "mebow.json"
    p.write_bytes(data)
    labels = check_read(lambda: load_mebow_orientations(p), "mebow.json")
    if labels is not None:
        assert all(math.isfinite(v) for v in labels.values())


@PROPS
@given(data=mutated_json(persons_list()))
def test_persons_reader(base: Path, data: bytes) -> None:
    p = base / "real" / "persons.json"
    p.write_bytes(data)
    ds = check_read(lambda: RealPersons(p), "persons.json")
    if ds is not None:
        _read_all(ds)


AL_TOKENS = ["<annorect>", "</annorect>", "<x1>", "ten", "-5", "1e400", "nan", "</annotation>", "<image>", ""]
CSV_TOKENS = ["nan", "inf", "x", "", "test_00001.png", "val_1", "1e400", "-90"]


@PROPS
@given(al=mutated_text(TUD_AL, AL_TOKENS), csv_text=mutated_text(TUD_CSV, CSV_TOKENS), which=st.integers(0, 2))
def test_tud_reader(base: Path, al: bytes, csv_text: bytes, which: int) -> None:
    d = base / "tud"
    (d / "viewpoints_test.al").write_bytes(al if which != 1 else TUD_AL.encode())
    (d / "finalMeanAnnotationTUD.csv").write_bytes(csv_text if which != 0 else TUD_CSV.encode())
    ds = check_read(lambda: TudMultiview(d, split="test"), "viewpoints_test.al", "finalMeanAnnotationTUD.csv")
    if ds is not None:
        _read_all(ds)


BOXES = [{"image": "a.png", "bbox": [10, 5, 40, 60], "score": 0.9}, {"image_id": 785, "bbox": [1.5, 2, 3, 4]}]
COCO_BOXES = {"images": [{"id": 1, "file_name": "a.png"}],
              "annotations": [{"id": 3, "image_id": 1, "bbox": [1, 2, 30, 40], "category_id": 1}]}


@PROPS
@given(data=st.one_of(mutated_json(BOXES), mutated_json(COCO_BOXES)))
def test_boxes_reader(base: Path, data: bytes) -> None:
    p = base / "boxes.json"
    p.write_bytes(data)
    table = check_read(lambda: load_boxes(p), "boxes.json")
    if table is not None:
        for boxes in table.boxes.values():
            for b in boxes:
                assert all(math.isfinite(v) for v in b) and b[2] > 0 and b[3] > 0, b
