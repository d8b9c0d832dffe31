"""The malformed-input table: each case breaks one input of one command and says which file the one-line
error must name and which outputs must not exist afterwards.

A case's ``setup(world, tmp)`` writes its broken copy under `tmp` and returns (argv, name, absent): the
command line arguments (the first one picks the CLI: "pedrec" or "simgen"), a string the error line must
contain (the file at fault) and the paths that must not exist after the failure.
"""

from __future__ import annotations

import json
import os
import pickle
import shutil
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from tests.bad_input.world import World, coco_dict, copy_tree, persons_list, tiny_checkpoint, train_config_dict

Setup = Callable[[World, Path], tuple[list[str], str, list[Path]]]
MARKER = "PWNED_BY_CHECKPOINT"  # a code payload would create this file; it must never appear


@dataclass(frozen=True)
class Case:
    id: str
    setup: Setup


CASES: list[Case] = []


def case(id_: str, setup: Setup) -> None:
    CASES.append(Case(id_, setup))


def s(p: Path | str) -> str:
    return str(p)


# --- the commands, each given one input -----------------------------------------------------------------------


def dataset_commands(w: World, t: Path, d: Path) -> dict[str, tuple[list[str], list[Path]]]:
    """Every command that reads a PedRec dataset directory, run on `d` -> {name: (argv, outputs)}."""
    cfg = s(w.config)
    return {
        "show": (["simgen", "show", s(d), "--index", "0", "--out", s(t / "x.png")], [t / "x.png"]),
        "stats": (["simgen", "stats", s(d), "--out", s(t / "stats"), "--thumbnails", "2"], [t / "stats"]),
        "coco": (["simgen", "export", "coco", s(d), "--out", s(t / "c.json"), "--images-dir", s(t / "img")],
                 [t / "c.json", t / "img"]),
        "usd": (["simgen", "export", "usd", s(d), "--scene", "0", "--out", s(t / "s.usda")], [t / "s.usda"]),
        "eval": (["pedrec", "eval", "--checkpoint", s(w.ckpt), "--data", s(d), "--out", s(t / "ev"), "--no-progress"],
                 [t / "ev"]),
        "train": (["pedrec", "train", "--config", cfg, "--out", s(t / "run"), "--set", f"data.train.0.path={d}"],
                  [t / "run"]),
        "lrfind": (["pedrec", "lr-find", "--config", cfg, "--out", s(t / "run"), "--set", f"data.train.0.path={d}"],
                   [t / "run"]),
        "train_val": (["pedrec", "train", "--config", cfg, "--out", s(t / "run"), "--set", f"data.val.0.path={d}"],
                      [t / "run"]),
    }


def checkpoint_commands(w: World, t: Path, c: Path) -> dict[str, tuple[list[str], list[Path]]]:
    """Every command that reads a checkpoint, given `c` -> {name: (argv, outputs)}."""
    cfg = s(w.config)
    return {
        "eval": (["pedrec", "eval", "--checkpoint", s(c), "--data", s(w.ds), "--out", s(t / "ev"), "--no-progress"],
                 [t / "ev"]),
        "predict": (["pedrec", "predict", s(w.images), "--checkpoint", s(c), "--boxes", s(w.boxes),
                     "--out", s(t / "pr")], [t / "pr"]),
        "export": (["pedrec", "export", s(c), "--onnx", s(t / "m.onnx")], [t / "m.onnx"]),
        "init": (["pedrec", "train", "--config", cfg, "--out", s(t / "run"), "--set", f"init_checkpoint={c}"],
                 [t / "run"]),
        "pretrained": (["pedrec", "train", "--config", cfg, "--out", s(t / "run"), "--set", f"model.pretrained={c}"],
                       [t / "run"]),
    }


# --- manifest.json ----------------------------------------------------------------------------------------------


def _drop(key: str) -> Callable[[dict], Any]:
    return lambda m: {k: v for k, v in m.items() if k != key}


def _set(key: str, value: Any) -> Callable[[dict], Any]:
    return lambda m: {**m, key: value}


def _entry(**changes: Any) -> Callable[[dict], Any]:
    def f(m: dict) -> dict:
        e = dict(m["shards"][0])
        for k, v in changes.items():
            if v is _DROP:
                e.pop(k)
            else:
                e[k] = v
        return {**m, "shards": [e, *m["shards"][1:]]}

    return f


_DROP = object()
RAW = "raw"  # marks manifest variants given as raw text

MANIFESTS: dict[str, Any] = {
    "empty": b"",
    "garbage": bytes(range(256)) * 3,
    "truncated": ("bytes", lambda raw: raw[: len(raw) // 2]),
    "list": lambda m: [m],
    "null": lambda m: None,
    "number": lambda m: 7,
    "no_shards": _drop("shards"),
    "no_schema_version": _drop("schema_version"),
    "schema_version_list": _set("schema_version", [1]),
    "schema_version_2": _set("schema_version", "2.0"),
    "shards_object": _set("shards", {"a": 1}),
    "shards_string": _set("shards", "shards/000000.h5"),
    "shards_null": _set("shards", None),
    "shards_number": _set("shards", 3),
    "entry_number": lambda m: {**m, "shards": [1]},
    "entry_list": lambda m: {**m, "shards": [["shards/000000.h5", 2, 4]]},
    "entry_no_name": _entry(name=_DROP),
    "entry_no_frames": _entry(frames=_DROP),
    "entry_no_records": _entry(records=_DROP),
    "entry_no_sha256": _entry(sha256=_DROP),
    "frames_string": _entry(frames="2"),
    "frames_negative": _entry(frames=-1),
    "frames_float": _entry(frames=1.5),
    "frames_bool": _entry(frames=True),
    "frames_null": _entry(frames=None),
    "frames_huge": _entry(frames=10**30),
    "records_string": _entry(records="four"),
    "records_negative": _entry(records=-4),
    "records_more": _entry(records=9),
    "records_fewer": _entry(records=1),
    "frames_more": _entry(frames=5),
    "name_number": _entry(name=5),
    "name_empty": _entry(name=""),
    "name_missing": _entry(name="shards/nope.h5"),
    "name_directory": _entry(name="shards"),
    "name_absolute": _entry(name="/etc/hostname"),
    "name_outside": _entry(name="../outside.h5"),
    "sha256_number": _entry(sha256=5),
    "actions_string": _set("actions", "walk"),
    "actions_numbers": _set("actions", [1, 2]),
    "config_list": _set("config", [1, 2]),
    "config_fps_string": _set("config", {"fps": "fast"}),
    "frames_nan": (RAW, lambda text: text.replace('"frames": 2', '"frames": NaN', 1)),
    "frames_infinity": (RAW, lambda text: text.replace('"frames": 2', '"frames": Infinity', 1)),
}


def _write_manifest(d: Path, variant: Any) -> None:
    path = d / "manifest.json"
    raw = path.read_bytes()
    if isinstance(variant, bytes):
        path.write_bytes(variant)
    elif isinstance(variant, tuple) and variant[0] == RAW:
        path.write_text(variant[1](json.dumps(json.loads(raw), indent=1)))
    elif isinstance(variant, tuple):
        path.write_bytes(variant[1](raw))
    else:
        path.write_text(json.dumps(variant(json.loads(raw))))


def _manifest_setup(variant: Any, command: str) -> Setup:
    def setup(w: World, t: Path):
        d = copy_tree(w.ds, t / "ds")
        _write_manifest(d, variant)
        argv, outs = dataset_commands(w, t, d)[command]
        return argv, "manifest.json", outs

    return setup


def _manifest_dir_setup(command: str) -> Setup:
    def setup(w: World, t: Path):
        d = copy_tree(w.ds, t / "ds")
        (d / "manifest.json").unlink()
        (d / "manifest.json").mkdir()
        argv, outs = dataset_commands(w, t, d)[command]
        return argv, "manifest.json", outs

    return setup


ALL_DATASET_COMMANDS = ("show", "stats", "coco", "usd", "eval", "train", "lrfind", "train_val")
_EVERYWHERE = ("garbage", "shards_object", "entry_no_name", "records_more", "name_missing")
for _name, _variant in MANIFESTS.items():
    if _name == "config_fps_string":  # only the USD export reads the frame rate
        commands: tuple[str, ...] = ("usd",)
    elif _name in _EVERYWHERE:
        commands = ALL_DATASET_COMMANDS
    else:
        commands = ("show", "stats", "coco", "eval", "train")
    for _cmd in commands:
        case(f"manifest-{_name}-{_cmd}", _manifest_setup(_variant, _cmd))
for _cmd in ("show", "eval", "train"):
    case(f"manifest-is-directory-{_cmd}", _manifest_dir_setup(_cmd))


# --- the dataset directory itself ------------------------------------------------------------------------------


def _dataset_path_setup(kind: str, command: str) -> Setup:
    def setup(w: World, t: Path):
        if kind == "missing":
            d = t / "nope"
        elif kind == "file":
            d = t / "file.txt"
            d.write_text("hello")
        elif kind == "empty_dir":
            d = t / "empty"
            d.mkdir()
        else:  # no shards: a valid manifest with an empty list
            d = copy_tree(w.ds, t / "ds")
            m = json.loads((d / "manifest.json").read_text())
            (d / "manifest.json").write_text(json.dumps({**m, "shards": []}))
        argv, outs = dataset_commands(w, t, d)[command]
        return argv, d.name, outs

    return setup


for _kind in ("missing", "file", "empty_dir", "no_shards"):
    for _cmd in ALL_DATASET_COMMANDS:
        case(f"dataset-{_kind}-{_cmd}", _dataset_path_setup(_kind, _cmd))


# --- shards -----------------------------------------------------------------------------------------------------


def _h5_edit(fn: Callable[[h5py.File], None]) -> Callable[[Path], None]:
    def edit(p: Path) -> None:
        with h5py.File(p, "r+") as f:
            fn(f)

    return edit


def _replace(name: str, value: Any) -> Callable[[h5py.File], None]:
    def fn(f: h5py.File) -> None:
        del f[name]
        f.create_dataset(name, data=value)

    return fn


def _bad_image(f: h5py.File) -> None:
    f["frames/image"][0] = np.frombuffer(b"not an image at all", dtype=np.uint8)


def _corrupt_middle(p: Path) -> None:
    b = bytearray(p.read_bytes())
    mid = len(b) // 2
    b[mid: mid + 2048] = b"\xff" * 2048
    p.write_bytes(bytes(b))


def _corrupt_header(p: Path) -> None:
    b = bytearray(p.read_bytes())
    b[100:1100] = os.urandom(1000)
    p.write_bytes(bytes(b))


def _as_dir(p: Path) -> None:
    p.unlink()
    p.mkdir()


SHARDS: dict[str, Callable[[Path], None]] = {
    "empty": lambda p: p.write_bytes(b""),
    "garbage": lambda p: p.write_bytes(os.urandom(5000)),
    "truncated_half": lambda p: p.write_bytes(p.read_bytes()[: p.stat().st_size // 2]),
    "truncated_head": lambda p: p.write_bytes(p.read_bytes()[:96]),
    "truncated_tail": lambda p: p.write_bytes(p.read_bytes()[:-200]),
    "missing": lambda p: p.unlink(),
    "directory": _as_dir,
    "corrupt_middle": _corrupt_middle,
    "corrupt_header": _corrupt_header,
    "no_bbox": _h5_edit(lambda f: f.__delitem__("persons/bbox")),
    "no_image": _h5_edit(lambda f: f.__delitem__("frames/image")),
    "no_persons_group": _h5_edit(lambda f: f.__delitem__("persons")),
    "no_K": _h5_edit(lambda f: f.__delitem__("frames/K")),
    "joints_wrong_shape": _h5_edit(_replace("persons/joints_2d", np.zeros((4, 26, 3), np.float32))),
    "bbox_strings": _h5_edit(_replace("persons/bbox", np.array([b"a", b"b", b"c", b"d"]))),
    "bbox_scalar": _h5_edit(_replace("persons/bbox", 3.0)),
    "frame_out_of_range": _h5_edit(_replace("persons/frame", np.array([0, 0, 99, 1], np.int64))),
    "fewer_records": _h5_edit(_replace("persons/frame", np.array([0, 0, 1], np.int64))),
    "width_wrong_length": _h5_edit(_replace("frames/width", np.array([96], np.int32))),
    "image_undecodable": _h5_edit(_bad_image),
    "K_wrong_shape": _h5_edit(_replace("frames/K", np.zeros((2, 2, 2)))),
}


def _shard_setup(variant: Callable[[Path], None], command: str) -> Setup:
    def setup(w: World, t: Path):
        d = copy_tree(w.ds, t / "ds")
        variant(d / "shards" / "000000.h5")
        argv, outs = dataset_commands(w, t, d)[command]
        return argv, "000000.h5", outs

    return setup


for _name, _variant in SHARDS.items():
    # stats and the USD export never decode a frame's image
    for _cmd in [c for c in ALL_DATASET_COMMANDS if not (_name == "image_undecodable" and c in ("stats", "usd"))]:
        case(f"shard-{_name}-{_cmd}", _shard_setup(_variant, _cmd))


# --- checkpoints ------------------------------------------------------------------------------------------------


class _Payload:
    """Pickles to a call of os.system that would create the marker file."""

    def __init__(self, marker: Path) -> None:
        self.marker = marker

    def __reduce__(self):
        return (os.system, (f"touch {self.marker}",))


def _save_torch(obj: Any, p: Path) -> None:
    import torch

    p.parent.mkdir(parents=True, exist_ok=True)
    torch.save(obj, p)


def _load_raw(w: World) -> dict:
    import torch

    return torch.load(w.ckpt, weights_only=True)


def _ckpt_variant(name: str, w: World, t: Path) -> Path:
    import torch

    p = t / "bad.pt"
    data = _load_raw(w)
    if name == "missing":
        return t / "nope.pt"
    if name == "directory":
        p.mkdir()
    elif name == "empty":
        p.write_bytes(b"")
    elif name == "garbage":
        p.write_bytes(bytes(range(233, 256)) * 40)
    elif name == "text":
        p.write_text("these are not weights\n")
    elif name == "truncated":
        p.write_bytes(w.ckpt.read_bytes()[: w.ckpt.stat().st_size // 2])
    elif name == "raw_pickle_code":
        p.write_bytes(pickle.dumps(_Payload(t / MARKER)))
    elif name == "torch_code":
        _save_torch({"format": "pedrec-checkpoint", "x": _Payload(t / MARKER)}, p)
    elif name == "numpy_array":
        _save_torch({"w": np.zeros(3)}, p)
    elif name == "state_dict_only":
        _save_torch(data["model_state"], p)
    elif name == "list":
        _save_torch([1, 2, 3], p)
    elif name == "wrong_format":
        _save_torch({**data, "format": "something-else"}, p)
    elif name == "wrong_version":
        _save_torch({**data, "version": 99}, p)
    elif name == "no_model_config":
        _save_torch({k: v for k, v in data.items() if k != "model_config"}, p)
    elif name == "model_config_list":
        _save_torch({**data, "model_config": [1]}, p)
    elif name == "bad_backbone":
        _save_torch({**data, "model_config": {**data["model_config"], "backbone": "resnet9000"}}, p)
    elif name == "input_height_string":
        _save_torch({**data, "model_config": {**data["model_config"], "input_height": "tall"}}, p)
    elif name == "unknown_config_key":
        _save_torch({**data, "model_config": {**data["model_config"], "wings": 2}}, p)
    elif name == "other_deconv":
        tiny_checkpoint(p, deconv_channels=16)
    elif name == "other_backbone":
        tiny_checkpoint(p, backbone="resnet34")
    elif name == "missing_key":
        state = dict(data["model_state"])
        state.pop(sorted(state)[0])
        _save_torch({**data, "model_state": state}, p)
    elif name == "extra_key":
        _save_torch({**data, "model_state": {**data["model_state"], "extra.weight": torch.zeros(2)}}, p)
    elif name == "state_strings":
        _save_torch({**data, "model_state": {k: "x" for k in data["model_state"]}}, p)
    elif name == "state_list":
        _save_torch({**data, "model_state": [1, 2]}, p)
    elif name == "extra_list":
        _save_torch({**data, "extra": [1]}, p)
    else:
        raise KeyError(name)
    return p


CHECKPOINTS = ("missing", "directory", "empty", "garbage", "text", "truncated", "raw_pickle_code", "torch_code",
               "numpy_array", "state_dict_only", "list", "wrong_format", "wrong_version", "no_model_config",
               "model_config_list", "bad_backbone", "input_height_string", "unknown_config_key", "other_deconv",
               "other_backbone", "missing_key", "extra_key", "state_strings", "state_list", "extra_list")
# pretrained= files are plain state dicts: a whole PedRec checkpoint is fine there, so only the unreadable ones
PRETRAINED_BAD = ("missing", "directory", "empty", "garbage", "text", "truncated", "raw_pickle_code", "torch_code",
                  "numpy_array", "list", "state_strings")


def _ckpt_setup(variant: str, command: str) -> Setup:
    def setup(w: World, t: Path):
        p = _ckpt_variant(variant, w, t)
        argv, outs = checkpoint_commands(w, t, p)[command]
        return argv, p.name, [*outs, t / MARKER]

    return setup


# weights of another config are a fine checkpoint on their own; only init_checkpoint= compares them with a config.
# A broken model_config beside fitting weights matters only where the model is built from it.
_OWN_CONFIG_ONLY = ("bad_backbone", "input_height_string", "unknown_config_key")
for _name in CHECKPOINTS:
    if _name in ("other_deconv", "other_backbone"):
        commands = ("init",)
    elif _name in _OWN_CONFIG_ONLY:
        commands = ("eval", "predict", "export")
    else:
        commands = ("eval", "predict", "export", "init")
    for _cmd in commands:
        case(f"checkpoint-{_name}-{_cmd}", _ckpt_setup(_name, _cmd))
for _name in PRETRAINED_BAD:
    case(f"checkpoint-{_name}-pretrained", _ckpt_setup(_name, "pretrained"))


# --- --resume -------------------------------------------------------------------------------------------------


def _resume_setup(variant: str) -> Setup:
    def setup(w: World, t: Path):
        run = t / "run"
        run.mkdir()
        last = run / "last.pt"
        if variant in ("garbage", "empty", "truncated", "raw_pickle_code", "torch_code", "directory",
                       "state_dict_only", "other_deconv"):
            src = _ckpt_variant(variant, w, t)
            if src.is_dir():
                last.mkdir()
            else:
                shutil.copy(src, last)
        elif variant == "model_only":
            shutil.copy(w.ckpt, last)
        elif variant != "no_last":
            import torch

            data = torch.load(_trained_run(w) / "last.pt", weights_only=True)
            extra = data["extra"]
            if variant == "no_optimizer":
                extra.pop("optimizer")
            elif variant == "optimizer_garbage":
                extra["optimizer"] = {"state": 5, "param_groups": "x"}
            elif variant == "epoch_string":
                extra["epoch"] = "one"
            elif variant == "history_number":
                extra["history"] = 3
            elif variant == "rng_garbage":
                extra["rng"] = {"torch": 1}
            elif variant == "config_not_dict":
                extra["config"] = "x"
            elif variant == "loss_missing":
                extra.pop("loss")
            else:
                raise KeyError(variant)
            _save_torch(data, last)
        argv = ["pedrec", "train", "--config", s(w.config), "--out", s(run), "--resume"]
        return argv, "last.pt", [t / MARKER, run / "config.yaml"]

    return setup


def _trained_run(w: World) -> Path:
    """A run folder of one finished epoch of the world's config (trained once per world)."""
    from pedrec.cli import main

    out = w.root / "trained"
    if not (out / "last.pt").is_file():
        assert main(["train", "--config", s(w.config), "--out", s(out)]) == 0
    return out


for _name in ("no_last", "garbage", "empty", "truncated", "raw_pickle_code", "torch_code", "directory",
              "state_dict_only", "model_only", "other_deconv", "no_optimizer", "optimizer_garbage", "epoch_string",
              "history_number", "rng_garbage", "config_not_dict", "loss_missing"):
    case(f"resume-{_name}", _resume_setup(_name))


# --- training configs -----------------------------------------------------------------------------------------


def _config_setup(text: bytes | None, command: str = "train", name: str = "cfg.yaml") -> Setup:
    def setup(w: World, t: Path):
        p = t / name
        if text is None:
            p.mkdir()
        else:
            p.write_bytes(text)
        return ["pedrec", command, "--config", s(p), "--out", s(t / "run")], p.name, [t / "run"]

    return setup


for _cmd in ("train", "lr-find"):
    case(f"config-empty-{_cmd}", _config_setup(b"", _cmd))
    case(f"config-garbage-{_cmd}", _config_setup(bytes(range(256)), _cmd))
    case(f"config-list-{_cmd}", _config_setup(b"- 1\n- 2\n", _cmd))
    case(f"config-directory-{_cmd}", _config_setup(None, _cmd))
    case(f"config-bad-yaml-{_cmd}", _config_setup(b"data: [1, 2\n", _cmd))
    case(f"config-missing-{_cmd}", lambda w, t, c=_cmd: (["pedrec", c, "--config", s(t / "nope.yaml")], "nope.yaml",
                                                             []))


def _config_with(changes: Callable[[dict], dict], name: str, command: str = "train") -> Setup:
    def setup(w: World, t: Path):
        import yaml

        p = t / "cfg.yaml"
        p.write_text(yaml.safe_dump(changes(train_config_dict(w.ds))))
        return ["pedrec", command, "--config", s(p), "--out", s(t / "run")], name, [t / "run"]

    return setup


def _source(**kw: Any) -> Callable[[dict], dict]:
    return lambda c: {**c, "data": {**c["data"], "train": [kw]}}


def _coco_missing_images(w: World, t: Path) -> Path:
    d = t / "coco"
    d.mkdir()
    shutil.copy(w.coco, d / "ann.json")
    shutil.copy(w.coco.parent / "a.png", d / "a.png")  # b.png is missing
    return d / "ann.json"


def _coco_source_setup(kind: str) -> Setup:
    def setup(w: World, t: Path):
        import yaml

        if kind == "missing_images":
            ann, name = _coco_missing_images(w, t), "b.png"
            images = ann.parent
        elif kind == "undecodable_image":
            ann = copy_tree(w.coco.parent, t / "coco") / "ann.json"
            (ann.parent / "b.png").write_bytes(b"PNG? no")
            images, name = ann.parent, "b.png"
        else:  # images folder missing
            ann, images, name = w.coco, t / "no_images", "no_images"
        cfg = train_config_dict(w.ds)
        cfg["data"]["train"] = [{"kind": "coco", "path": str(ann), "images": str(images), "name": "coco"}]
        p = t / "cfg.yaml"
        p.write_text(yaml.safe_dump(cfg))
        return ["pedrec", "train", "--config", s(p), "--out", s(t / "run")], name, [t / "run"]

    return setup


for _kind in ("missing_images", "undecodable_image", "no_image_folder"):
    case(f"train-coco-{_kind}", _coco_source_setup(_kind))
case("train-source-missing-dir", _config_with(_source(path="/nonexistent/ds"), "/nonexistent/ds"))
case("train-source-is-file", lambda w, t: _config_with(_source(path=str(w.config)), "train.yaml")(w, t))
case("train-h36m-missing", _config_with(_source(kind="h36m", path="/nonexistent/h36m"), "/nonexistent/h36m"))
case("train-tud-missing", _config_with(_source(kind="tud", path="/nonexistent/tud"), "/nonexistent/tud"))


# --- output paths -----------------------------------------------------------------------------------------------


def _out_setup(command: str, kind: str) -> Setup:
    def setup(w: World, t: Path):
        blocker = t / "blocker"
        blocker.write_text("a file")
        target = blocker if kind == "is_file" else blocker / "sub" / "out"
        if kind == "is_dir":
            target = t / "adir"
            target.mkdir()
        cfg = s(w.config)
        argv = {
            "train": ["pedrec", "train", "--config", cfg, "--out", s(target)],
            "lr-find": ["pedrec", "lr-find", "--config", cfg, "--out", s(target)],
            "eval": ["pedrec", "eval", "--checkpoint", s(w.ckpt), "--data", s(w.ds), "--out", s(target),
                     "--no-progress"],
            "predict": ["pedrec", "predict", s(w.images), "--checkpoint", s(w.ckpt), "--boxes", s(w.boxes),
                        "--out", s(target)],
            "export": ["pedrec", "export", s(w.ckpt), "--onnx", s(target)],
            "stats": ["simgen", "stats", s(w.ds), "--out", s(target), "--thumbnails", "0"],
            "show": ["simgen", "show", s(w.ds), "--index", "0", "--out", s(target)],
            "coco": ["simgen", "export", "coco", s(w.ds), "--out", s(target), "--no-images"],
            "coco_images": ["simgen", "export", "coco", s(w.ds), "--out", s(t / "c.json"), "--images-dir", s(target)],
            "usd": ["simgen", "export", "usd", s(w.ds), "--scene", "0", "--out", s(target) + ".usda"],
        }[command]
        if command == "usd" and kind == "is_file":
            blocker = t / "blocker.usda"
            blocker.mkdir()
            argv[-1] = s(blocker)
        absent = [t / "c.json"] if command == "coco_images" else []
        return argv, "blocker" if kind != "is_dir" else "adir", absent

    return setup


for _cmd in ("train", "lr-find", "eval", "predict", "stats", "coco_images"):
    case(f"out-is-file-{_cmd}", _out_setup(_cmd, "is_file"))
    case(f"out-parent-is-file-{_cmd}", _out_setup(_cmd, "parent_is_file"))
for _cmd in ("export", "show", "coco", "usd"):
    case(f"out-parent-is-file-{_cmd}", _out_setup(_cmd, "parent_is_file"))
for _cmd in ("export", "show", "coco"):
    case(f"out-is-dir-{_cmd}", _out_setup(_cmd, "is_dir"))
case("out-is-dir-usd", _out_setup("usd", "is_file"))


# --- boxes JSON (pedrec predict) -------------------------------------------------------------------------------

BOXES: dict[str, Any] = {
    "empty": b"",
    "garbage": bytes(range(256)),
    "truncated": b'[{"image": "a.png", "bbox": [1, 2',
    "number": 5,
    "string": "a.png",
    "null": None,
    "object_without_annotations": {"a.png": [1, 2, 3, 4]},
    "entry_number": [5],
    "entry_list": [[1, 2, 3, 4]],
    "no_bbox": [{"image": "a.png"}],
    "no_image": [{"bbox": [1, 2, 3, 4]}],
    "bbox_null": [{"image": "a.png", "bbox": None}],
    "bbox_has_null": [{"image": "a.png", "bbox": [1, None, 3, 4]}],
    "bbox_strings": [{"image": "a.png", "bbox": ["ten", 2, 3, 4]}],
    "bbox_numeric_strings": [{"image": "a.png", "bbox": ["10", "2", "30", "40"]}],
    "bbox_bools": [{"image": "a.png", "bbox": [True, 2, 3, 4]}],
    "bbox_object": [{"image": "a.png", "bbox": {"x": 1}}],
    "bbox_short": [{"image": "a.png", "bbox": [1, 2, 3]}],
    "bbox_long": [{"image": "a.png", "bbox": [1, 2, 3, 4, 5, 6]}],
    "bbox_nested": [{"image": "a.png", "bbox": [[1, 2], [3, 4]]}],
    "bbox_negative_width": [{"image": "a.png", "bbox": [1, 2, -30, 40]}],
    "bbox_zero_height": [{"image": "a.png", "bbox": [1, 2, 30, 0]}],
    "bbox_infinite": (RAW, '[{"image": "a.png", "bbox": [1, 2, Infinity, 40]}]'),
    "bbox_nan": (RAW, '[{"image": "a.png", "bbox": [NaN, 2, 30, 40]}]'),
    "bbox_huge": [{"image": "a.png", "bbox": [1, 2, 1e300, 1e300]}],
    "score_string": [{"image": "a.png", "bbox": [1, 2, 30, 40], "score": "high"}],
    "score_null": [{"image": "a.png", "bbox": [1, 2, 30, 40], "score": None}],
    "score_nan": (RAW, '[{"image": "a.png", "bbox": [1, 2, 30, 40], "score": NaN}]'),
    "score_list": [{"image": "a.png", "bbox": [1, 2, 30, 40], "score": [1]}],
    "fifth_value_string": [{"image": "a.png", "bbox": [1, 2, 30, 40, "x"]}],
    "image_number": [{"image": 5, "bbox": [1, 2, 30, 40]}],
    "image_null": [{"image": None, "bbox": [1, 2, 30, 40]}],
    "image_list": [{"image": ["a.png"], "bbox": [1, 2, 30, 40]}],
    "image_id_object": [{"image_id": {"a": 1}, "bbox": [1, 2, 30, 40]}],
    "category_string": [{"image": "a.png", "bbox": [1, 2, 30, 40], "category_id": "person"}],
    "matches_nothing": [{"image": "zebra.png", "bbox": [1, 2, 30, 40]}],
    "results_match_nothing": [{"image_id": 123456, "bbox": [1, 2, 30, 40], "score": 0.5}],
    "coco_images_not_list": {"images": 5, "annotations": []},
    "coco_annotations_not_list": {"images": [], "annotations": {"a": 1}},
    "coco_image_entry_number": {"images": [5], "annotations": []},
    "coco_image_no_file_name": {"images": [{"id": 1}], "annotations": []},
    "coco_image_file_name_null": {"images": [{"id": 1, "file_name": None}], "annotations": []},
    "coco_image_id_list": {"images": [{"id": [1], "file_name": "a.png"}], "annotations": []},
    "coco_ann_number": {"images": [{"id": 1, "file_name": "a.png"}], "annotations": [7]},
    "coco_ann_bbox_null": {"images": [{"id": 1, "file_name": "a.png"}],
                           "annotations": [{"image_id": 1, "bbox": None}]},
    "coco_ann_bbox_strings": {"images": [{"id": 1, "file_name": "a.png"}],
                              "annotations": [{"image_id": 1, "bbox": ["a", "b", "c", "d"]}]},
    "coco_ann_unknown_image": {"images": [{"id": 1, "file_name": "a.png"}],
                               "annotations": [{"image_id": 2, "bbox": [1, 2, 30, 40]}]},
    "coco_ann_image_id_list": {"images": [{"id": 1, "file_name": "a.png"}],
                               "annotations": [{"image_id": [1], "bbox": [1, 2, 30, 40]}]},
    "coco_no_images": {"annotations": []},
    "coco_matches_nothing": {"images": [{"id": 1, "file_name": "zebra.png"}],
                             "annotations": [{"image_id": 1, "bbox": [1, 2, 30, 40]}]},
    "coco_iscrowd_string": {"images": [{"id": 1, "file_name": "a.png"}],
                            "annotations": [{"image_id": 1, "bbox": [1, 2, 30, 40], "iscrowd": "no"}]},
}


def _boxes_setup(content: Any) -> Setup:
    def setup(w: World, t: Path):
        p = t / "boxes.json"
        if isinstance(content, bytes):
            p.write_bytes(content)
        elif isinstance(content, tuple):
            p.write_text(content[1])
        else:
            p.write_text(json.dumps(content))
        argv = ["pedrec", "predict", s(w.images), "--checkpoint", s(w.ckpt), "--boxes", s(p), "--out", s(t / "pr")]
        return argv, "boxes.json", [t / "pr"]

    return setup


for _name, _content in BOXES.items():
    case(f"boxes-{_name}", _boxes_setup(_content))
case("boxes-missing", lambda w, t: (["pedrec", "predict", s(w.images), "--checkpoint", s(w.ckpt), "--boxes",
                                     s(t / "nope.json"), "--out", s(t / "pr")], "nope.json", [t / "pr"]))
case("boxes-directory", lambda w, t: ((t / "bx.json").mkdir() or ["pedrec", "predict", s(w.images), "--checkpoint",
                                       s(w.ckpt), "--boxes", s(t / "bx.json"), "--out", s(t / "pr")], "bx.json",
                                      [t / "pr"]))


# --- predict inputs --------------------------------------------------------------------------------------------


def _predict_input_setup(kind: str) -> Setup:
    def setup(w: World, t: Path):
        d = t / "in"
        name = "in"
        if kind == "missing":
            pass
        elif kind == "empty_dir":
            d.mkdir()
        elif kind == "no_images":
            d.mkdir()
            (d / "notes.txt").write_text("x")
        elif kind in ("undecodable", "zero_bytes", "text_as_png"):
            copy_tree(w.images, d)
            bad = d / "c.png"
            bad.write_bytes({"undecodable": os.urandom(300), "zero_bytes": b"", "text_as_png": b"hello"}[kind])
            name = "c.png"
        elif kind == "image_is_dir":
            copy_tree(w.images, d)
            (d / "b.png").unlink()
            (d / "b.png").mkdir()
            name = "b.png"  # a folder named b.png: the boxes name it, but it holds no image
        elif kind == "garbage_video":
            d = t / "clip.mp4"
            d.write_bytes(os.urandom(1000))
            name = "clip.mp4"
        elif kind == "wrong_suffix":
            d = t / "clip.txt"
            d.write_text("x")
            name = "clip.txt"
        boxes = t / "boxes.json"
        boxes.write_text(json.dumps([{"image": n, "bbox": [10, 5, 40, 60]} for n in ("a.png", "b.png", "c.png")]
                                    + [{"image_id": 0, "bbox": [1, 2, 30, 40]}]))
        argv = ["pedrec", "predict", s(d), "--checkpoint", s(w.ckpt), "--boxes", s(boxes), "--out", s(t / "pr")]
        return argv, name, [t / "pr"]

    return setup


for _kind in ("missing", "empty_dir", "no_images", "undecodable", "zero_bytes", "text_as_png", "garbage_video",
              "wrong_suffix"):
    case(f"predict-input-{_kind}", _predict_input_setup(_kind))
case("predict-detector-bad", lambda w, t: (["pedrec", "predict", s(w.images), "--checkpoint", s(w.ckpt),
                                            "--detector", "no_such_module:detect", "--out", s(t / "pr")],
                                           "no_such_module", [t / "pr"]))
case("predict-detector-garbage", lambda w, t: (["pedrec", "predict", s(w.images), "--checkpoint", s(w.ckpt),
                                                "--detector", "json:dumps", "--out", s(t / "pr")],
                                               "json:dumps", [t / "pr"]))


# --- COCO keypoint files (eval, train, stats) ----------------------------------------------------------------


def _coco_change(fn: Callable[[dict], Any]) -> Callable[[], Any]:
    return lambda: fn(coco_dict())


def _ann(**changes: Any) -> Callable[[dict], dict]:
    def f(c: dict) -> dict:
        a = dict(c["annotations"][0])
        for k, v in changes.items():
            if v is _DROP:
                a.pop(k)
            else:
                a[k] = v
        c["annotations"][0] = a
        return c

    return f


def _img(**changes: Any) -> Callable[[dict], dict]:
    def f(c: dict) -> dict:
        im = dict(c["images"][0])
        for k, v in changes.items():
            if v is _DROP:
                im.pop(k)
            else:
                im[k] = v
        c["images"][0] = im
        return c

    return f


COCOS: dict[str, Any] = {
    "empty": b"",
    "garbage": bytes(range(256)),
    "truncated": b'{"images": [{"id": 1, "file_name": "a.png"',
    "list_of_numbers": [1, 2],
    "null": None,
    "no_images": lambda c: {k: v for k, v in c.items() if k != "images"},
    "no_annotations": lambda c: {k: v for k, v in c.items() if k != "annotations"},
    "images_object": lambda c: {**c, "images": {"a": 1}},
    "annotations_string": lambda c: {**c, "annotations": "x"},
    "image_entry_number": lambda c: {**c, "images": [1, 2]},
    "image_no_id": _img(id=_DROP),
    "image_id_string": _img(id="one"),
    "image_id_list": _img(id=[1]),
    "image_no_file_name": _img(file_name=_DROP),
    "image_file_name_null": _img(file_name=None),
    "image_width_string": _img(width="wide"),
    "image_width_list": _img(width=[1]),
    "ann_entry_string": lambda c: {**c, "annotations": ["x"]},
    "ann_no_id": _ann(id=_DROP),
    "ann_id_string": _ann(id="ten"),
    "ann_id_list": _ann(id=[10]),
    "ann_no_image_id": _ann(image_id=_DROP),
    "ann_image_id_unknown": _ann(image_id=99),
    "ann_image_id_list": _ann(image_id=[1]),
    "ann_no_keypoints": _ann(keypoints=_DROP),
    "ann_keypoints_short": _ann(keypoints=[1, 2, 2]),
    "ann_keypoints_strings": _ann(keypoints=["a"] * 51),
    "ann_keypoints_nulls": _ann(keypoints=[None] * 51),
    "ann_keypoints_object": _ann(keypoints={"x": 1}),
    "ann_no_bbox": _ann(bbox=_DROP),
    "ann_bbox_null": _ann(bbox=None),
    "ann_bbox_strings": _ann(bbox=["a", "b", "c", "d"]),
    "ann_bbox_has_null": _ann(bbox=[1, None, 3, 4]),
    "ann_bbox_short": _ann(bbox=[1, 2]),
    "ann_category_list": _ann(category_id=[1]),
    "ann_iscrowd_string": _ann(iscrowd="yes"),
    "categories_object": lambda c: {**c, "categories": {"id": 1}},
    "category_id_string": lambda c: {**c, "categories": [{"id": "one", "name": "person"}]},
    "categories_entry_string": lambda c: {**c, "categories": ["person"]},
    "keypoints_nan": (RAW, lambda text: text.replace("20.0", "NaN", 1)),
}


def _write_json_variant(p: Path, variant: Any, base: Any) -> None:
    if isinstance(variant, bytes):
        p.write_bytes(variant)
    elif isinstance(variant, tuple):
        p.write_text(variant[1](json.dumps(base)))
    elif callable(variant):
        p.write_text(json.dumps(variant(json.loads(json.dumps(base)))))
    else:
        p.write_text(json.dumps(variant))


def _coco_setup(variant: Any, command: str) -> Setup:
    def setup(w: World, t: Path):
        d = copy_tree(w.coco.parent, t / "coco")
        ann = d / "ann.json"
        _write_json_variant(ann, variant, coco_dict())
        cfg = s(w.config)
        argv = {
            "eval": ["pedrec", "eval", "--checkpoint", s(w.ckpt), "--data", f"coco:{ann}", "--out", s(t / "ev"),
                     "--no-progress"],
            "train": ["pedrec", "train", "--config", cfg, "--out", s(t / "run"), "--set", "data.train.0.kind=coco",
                      "--set", f"data.train.0.path={ann}"],
            "stats": ["simgen", "stats", f"coco:{ann}", "--out", s(t / "stats"), "--thumbnails", "2"],
            "predict": ["pedrec", "predict", s(d), "--checkpoint", s(w.ckpt), "--boxes", s(ann), "--out",
                        s(t / "pr")],
        }[command]
        return argv, "ann.json", [t / "ev", t / "run", t / "stats", t / "pr"]

    return setup


for _name, _variant in COCOS.items():
    for _cmd in ("eval", "train", "stats") if _name not in ("garbage", "image_id_list", "ann_bbox_null") else (
            "eval", "train", "stats", "predict"):
        case(f"coco-{_name}-{_cmd}", _coco_setup(_variant, _cmd))


# --- MEBOW orientation files ------------------------------------------------------------------------------------

MEBOWS: dict[str, Any] = {
    "empty": b"",
    "garbage": bytes(range(256)),
    "list": [1, 2],
    "bad_key": {"one_ten": 45},
    "value_string": {"1_10": "north"},
    "value_null": {"1_10": None},
    "value_list": {"1_10": [45]},
    "value_nan": (RAW, lambda text: '{"1_10": NaN}'),
    "value_bool": {"1_10": True},
}


def _mebow_setup(variant: Any, command: str) -> Setup:
    def setup(w: World, t: Path):
        d = copy_tree(w.coco.parent, t / "coco")
        mebow = d / "mebow.json"
        _write_json_variant(mebow, variant, {"1_10": 45, "2_11": 270})
        ann = d / "ann.json"
        argv = {
            "eval": ["pedrec", "eval", "--checkpoint", s(w.ckpt), "--data", f"coco:{ann},mebow={mebow}",
                     "--out", s(t / "ev"), "--no-progress"],
            "stats": ["simgen", "stats", f"mebow:{mebow}", "--mebow-coco", s(ann), "--out", s(t / "stats"),
                      "--thumbnails", "0"],
            "train": ["pedrec", "train", "--config", s(w.config), "--out", s(t / "run"), "--set",
                      "data.train.0.kind=coco", "--set", f"data.train.0.path={ann}", "--set",
                      f"data.train.0.mebow={mebow}"],
        }[command]
        return argv, "mebow.json", [t / "ev", t / "stats", t / "run"]

    return setup


for _name, _variant in MEBOWS.items():
    for _cmd in ("eval", "stats", "train"):
        case(f"mebow-{_name}-{_cmd}", _mebow_setup(_variant, _cmd))


# --- persons.json (real_persons) --------------------------------------------------------------------------------


def _person(**changes: Any) -> Callable[[list], list]:
    def f(p: list) -> list:
        e = dict(p[0])
        for k, v in changes.items():
            if v is _DROP:
                e.pop(k)
            else:
                e[k] = v
        return [e, *p[1:]]

    return f


PERSONS: dict[str, Any] = {
    "empty": b"",
    "garbage": bytes(range(256)),
    "object": {"persons": []},
    "entry_number": [1],
    "no_id": _person(id=_DROP),
    "id_list": _person(id=[1]),
    "no_image": _person(image=_DROP),
    "image_null": _person(image=None),
    "image_missing_file": _person(image="images/zebra.png"),
    "no_bbox": _person(bbox=_DROP),
    "bbox_null": _person(bbox=None),
    "bbox_strings": _person(bbox=["a", 1, 2, 3]),
    "bbox_infinite": (RAW, lambda text: text.replace("[10.0, 5.0, 40.0, 60.0]", "[10.0, 5.0, Infinity, 60.0]", 1)),
    "keypoints_strings": _person(keypoints_coco17=[["a", "b", "c"]] * 17),
    "keypoints_short": _person(keypoints_coco17=[[1, 2, 2]]),
    "keypoints_ragged": _person(keypoints_coco17=[[1, 2]] * 17),
    "no_occlusion_flag": _person(keypoints_occlusion_labelled=_DROP),
}


def _persons_setup(variant: Any, command: str) -> Setup:
    def setup(w: World, t: Path):
        d = copy_tree(w.persons.parent, t / "real")
        p = d / "persons.json"
        _write_json_variant(p, variant, persons_list())
        name = "zebra.png" if variant is PERSONS["image_missing_file"] else "persons.json"
        argv = {
            "eval": ["pedrec", "eval", "--checkpoint", s(w.ckpt), "--data", f"real_persons:{p}", "--out", s(t / "ev"),
                     "--no-progress"],
            "stats": ["simgen", "stats", f"real_persons:{p}", "--out", s(t / "stats"), "--thumbnails", "2"],
            "predict": ["pedrec", "predict", s(d / "images"), "--checkpoint", s(w.ckpt), "--boxes", s(p), "--out",
                        s(t / "pr")],
            "train": ["pedrec", "train", "--config", s(w.config), "--out", s(t / "run"), "--set",
                      "data.train.0.kind=real_persons", "--set", f"data.train.0.path={p}"],
        }[command]
        return argv, name, [t / "ev", t / "stats", t / "pr", t / "run"]

    return setup


for _name, _variant in PERSONS.items():
    # statistics read no image (beyond a few random thumbnails): a missing image file is not their concern
    for _cmd in ("eval", "train") if _name == "image_missing_file" else ("eval", "stats", "train"):
        case(f"persons-{_name}-{_cmd}", _persons_setup(_variant, _cmd))


# --- TUD --------------------------------------------------------------------------------------------------------

TUDS: dict[str, tuple[str, bytes | None]] = {
    "al_empty": ("viewpoints_test.al", b""),
    "al_garbage": ("viewpoints_test.al", bytes(range(256))),
    "al_missing": ("viewpoints_test.al", None),
    "al_coordinate_text": ("viewpoints_test.al", b"<annotationlist><annotation><image><name>test/00001.png</name>"
                           b"</image><annorect><x1>ten</x1><y1>5</y1><x2>50</x2><y2>65</y2></annorect></annotation>"
                           b"</annotationlist>"),
    "al_no_name": ("viewpoints_test.al", b"<annotationlist><annotation><annorect><x1>1</x1></annorect></annotation>"
                   b"</annotationlist>"),
    "csv_missing": ("finalMeanAnnotationTUD.csv", None),
    "csv_garbage": ("finalMeanAnnotationTUD.csv", bytes(range(1, 256))),
    "csv_bad_angle": ("finalMeanAnnotationTUD.csv", b"image,angle\ntest_00001.png,10\ntest_00001.png,south\n"),
    "csv_wrong_count": ("finalMeanAnnotationTUD.csv", b"image,angle\ntest_00001.png,10\ntest_00002.png,90\n"),
    "csv_one_column": ("finalMeanAnnotationTUD.csv", b"image\ntest_00001.png\n"),
    "image_missing": ("test/00002.png", None),
}


def _tud_setup(variant: tuple[str, bytes | None], command: str) -> Setup:
    def setup(w: World, t: Path):
        d = copy_tree(w.tud, t / "tud")
        name, content = variant
        if content is None:
            (d / name).unlink()
        else:
            (d / name).write_bytes(content)
        argv = {
            "eval": ["pedrec", "eval", "--checkpoint", s(w.ckpt), "--data", f"tud:{d}", "--out", s(t / "ev"),
                     "--no-progress"],
            "stats": ["simgen", "stats", f"tud:{d}", "--out", s(t / "stats"), "--thumbnails", "2"],
            "train": ["pedrec", "train", "--config", s(w.config), "--out", s(t / "run"), "--set",
                      "data.train.0.kind=tud", "--set", f"data.train.0.path={d}", "--set", "data.train.0.split=test"],
        }[command]
        return argv, Path(name).name, [t / "ev", t / "stats", t / "run"]

    return setup


for _name, _variant in TUDS.items():
    for _cmd in ("eval", "train") if _name == "image_missing" else ("eval", "stats", "train"):
        case(f"tud-{_name}-{_cmd}", _tud_setup(_variant, _cmd))


# --- dataset specs and other options ---------------------------------------------------------------------------

SPECS = {
    "unknown_kind": "zebra:/tmp/x",
    "coco_images_missing": None,  # filled in the setup
    "bad_option": None,
    "h36m_garbage_npz": None,
}


def _spec_setup(kind: str, command: str) -> Setup:
    def setup(w: World, t: Path):
        if kind == "unknown_kind":
            spec, name = "zebra:/nonexistent/x", "zebra"
        elif kind == "coco_images_missing":
            spec, name = f"coco:{w.coco}:{t / 'no_images'}", "no_images"
        elif kind == "bad_option":
            spec, name = f"coco:{w.coco},wings=2", "wings"
        elif kind == "coco_missing_image_files":
            ann = _coco_missing_images(w, t)
            spec, name = f"coco:{ann}", "b.png"
        elif kind == "h36m_garbage_npz":
            npz = t / "h36m_test.npz"
            npz.write_bytes(os.urandom(500))
            (t / "imgs").mkdir()
            spec, name = f"h36m:{npz}:{t / 'imgs'}", "h36m_test.npz"
        elif kind == "h36m_npz_missing_key":
            npz = t / "h36m_test.npz"
            np.savez(npz, imgname=np.array(["S9_Walk.54138969/x_000001.jpg"]))
            (t / "imgs").mkdir()
            spec, name = f"h36m:{npz}:{t / 'imgs'}", "h36m_test.npz"
        elif kind == "h36m_npz_pickled_object":
            npz = t / "h36m_test.npz"
            np.savez(npz, imgname=np.array([{"a": 1}], dtype=object))
            (t / "imgs").mkdir()
            spec, name = f"h36m:{npz}:{t / 'imgs'}", "h36m_test.npz"
        elif kind == "json_unknown_content":
            p = t / "what.json"
            p.write_text('{"hello": 1}')
            spec, name = str(p), "what.json"
        else:
            raise KeyError(kind)
        argv = {
            "eval": ["pedrec", "eval", "--checkpoint", s(w.ckpt), "--data", spec, "--out", s(t / "ev"),
                     "--no-progress"],
            "stats": ["simgen", "stats", spec, "--out", s(t / "stats"), "--thumbnails", "2"],
        }[command]
        return argv, name, [t / "ev", t / "stats"]

    return setup


for _kind in ("unknown_kind", "coco_images_missing", "bad_option", "coco_missing_image_files", "h36m_garbage_npz",
              "h36m_npz_missing_key", "h36m_npz_pickled_object", "json_unknown_content"):
    for _cmd in ("eval",) if _kind == "coco_missing_image_files" else ("eval", "stats"):
        case(f"spec-{_kind}-{_cmd}", _spec_setup(_kind, _cmd))

case("eval-sim2real-missing", lambda w, t: (["pedrec", "eval", "--checkpoint", s(w.ckpt), "--sim2real",
                                             s(t / "nodata"), "--out", s(t / "ev")], "nodata", [t / "ev"]))
case("show-index-out-of-range", lambda w, t: (["simgen", "show", s(w.ds), "--index", "99", "--out", s(t / "x.png")],
                                              "ds", [t / "x.png"]))
case("usd-scene-missing", lambda w, t: (["simgen", "export", "usd", s(w.ds), "--scene", "42", "--out",
                                         s(t / "s.usda")], "ds", [t / "s.usda"]))
case("usd-bad-suffix", lambda w, t: (["simgen", "export", "usd", s(w.ds), "--scene", "0", "--out", s(t / "s.txt")],
                                     "s.txt", [t / "s.txt"]))


# --- options -----------------------------------------------------------------------------------------------------


def _option_setup(command: str, extra: list[str], name: str) -> Setup:
    def setup(w: World, t: Path):
        base = {
            "show": ["simgen", "show", s(w.ds), "--index", "0", "--out", s(t / "x.png")],
            "stats": ["simgen", "stats", s(w.ds), "--out", s(t / "stats")],
            "export": ["pedrec", "export", s(w.ckpt), "--onnx", s(t / "m.onnx")],
            "predict": ["pedrec", "predict", s(w.images), "--checkpoint", s(w.ckpt), "--boxes", s(w.boxes), "--out",
                        s(t / "pr")],
            "eval": ["pedrec", "eval", "--checkpoint", s(w.ckpt), "--data", s(w.ds), "--out", s(t / "ev"),
                     "--no-progress"],
            "train": ["pedrec", "train", "--config", s(w.config), "--out", s(t / "run")],
        }[command]
        return base + extra, name, [t / "x.png", t / "stats", t / "m.onnx", t / "pr", t / "ev", t / "run"]

    return setup


OPTIONS: dict[str, tuple[str, list[str], str]] = {
    "show-scale-inf": ("show", ["--scale", "inf"], "--scale"),
    "show-scale-nan": ("show", ["--scale", "nan"], "--scale"),
    "show-scale-huge": ("show", ["--scale", "1e9"], "--scale"),
    "show-scale-zero": ("show", ["--scale", "0"], "--scale"),
    "stats-thumbnails-negative": ("stats", ["--thumbnails", "-1"], "--thumbnails"),
    "export-opset-old": ("export", ["--opset", "5"], "--opset"),
    "export-opset-future": ("export", ["--opset", "99"], "--opset"),
    "export-batch-zero": ("export", ["--batch", "0"], "--batch"),
    "predict-threshold-nan": ("predict", ["--threshold", "nan"], "--threshold"),
    "predict-fovy-nan": ("predict", ["--fovy", "nan"], "--fovy"),
    "predict-device-banana": ("predict", ["--device", "banana"], "--device"),
    "predict-device-no-such-gpu": ("predict", ["--device", "cuda:99"], "--device"),
    "predict-batch-zero": ("predict", ["--batch-size", "0"], "--batch-size"),
    "predict-threads-negative": ("predict", ["--threads", "-2"], "--threads"),
    "eval-device-banana": ("eval", ["--device", "banana"], "--device"),
    "eval-workers-negative": ("eval", ["--workers", "-1"], "--workers"),
    "eval-limit-zero": ("eval", ["--limit", "0"], "--limit"),
    "train-epochs-zero": ("train", ["--epochs", "0"], "--epochs"),
    "train-set-unknown-key": ("train", ["--set", "wings=2"], "wings"),
    "train-set-negative-batch": ("train", ["--set", "data.batch_size=-1"], "data.batch_size"),
    "train-set-device-banana": ("train", ["--set", "device=banana"], "device"),
    "train-set-bad-yaml": ("train", ["--set", "data.train=[1, 2"], "data.train"),
    "train-set-source-not-mapping": ("train", ["--set", "data.train.0=5"], "data.train"),
}
for _id, (_cmd, _extra, _name) in OPTIONS.items():
    case(f"option-{_id}", _option_setup(_cmd, _extra, _name))


# --- unreadable files (only where permissions bind: not for root) ---------------------------------------------


def _unreadable_setup(which: str) -> Setup:
    def setup(w: World, t: Path):
        d = copy_tree(w.ds, t / "ds")
        target = {"manifest": d / "manifest.json", "shard": d / "shards" / "000000.h5"}.get(which)
        if which == "checkpoint":
            target = t / "c.pt"
            shutil.copy(w.ckpt, target)
            argv = ["pedrec", "export", s(target), "--onnx", s(t / "m.onnx")]
        elif which == "config":
            target = t / "c.yaml"
            shutil.copy(w.config, target)
            argv = ["pedrec", "train", "--config", s(target), "--out", s(t / "run")]
        elif which == "boxes":
            target = t / "b.json"
            shutil.copy(w.boxes, target)
            argv = ["pedrec", "predict", s(w.images), "--checkpoint", s(w.ckpt), "--boxes", s(target), "--out",
                    s(t / "pr")]
        else:
            argv = ["simgen", "show", s(d), "--index", "0", "--out", s(t / "x.png")]
        target.chmod(0)
        return argv, target.name, [t / "m.onnx", t / "run", t / "pr", t / "x.png"]

    return setup


if hasattr(os, "geteuid") and os.geteuid() != 0:  # root reads any file, so the case cannot be made there
    for _which in ("manifest", "shard", "checkpoint", "config", "boxes"):
        case(f"unreadable-{_which}", _unreadable_setup(_which))


# --- prior weight files (model.pretrained given as a file like the wheels' ones) ---------------------------------


def _prior_file_setup(backbone: str, damage: str) -> Setup:
    """`pedrec train` with model.pretrained = a missing path, a damaged copy of a wheel's weights file (truncated) or
    another network's file: one line naming the file, no run folder."""

    def setup(w: World, t: Path):
        from pedrec.nn.backbones import BACKBONES

        side = BACKBONES[backbone].min_input_size
        good = next(iter(BACKBONES[backbone].priors.values())).locate()
        if damage == "missing":
            bad = t / "gone" / good.name
        elif damage == "truncated":
            bad = t / good.name
            bad.write_bytes(good.read_bytes()[: good.stat().st_size // 2])
        elif backbone == "blazepose_full":  # the pose detector of the same wheel
            bad = good.parent.parent / "pose_detection" / "pose_detection.tflite"
        else:  # another EfficientNet-Lite variant's file
            bad = BACKBONES["efficientnet_lite2"].priors["imagenet"].locate()
        argv = ["pedrec", "train", "--config", s(w.config), "--out", s(t / "run"), "--set",
                f"model.backbone={backbone}", "--set", f"model.input_height={side}", "--set",
                f"model.input_width={side}", "--set", f"model.pretrained={bad}"]
        return argv, bad.name, [t / "run"]

    return setup


for _backbone in ("blazepose_full", "efficientnet_lite0"):
    for _damage in ("missing", "truncated", "wrong_architecture"):
        case(f"prior-file-{_backbone}-{_damage}", _prior_file_setup(_backbone, _damage))
