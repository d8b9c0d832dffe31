from dataclasses import dataclass, field
from typing import Literal

import pytest

from pedrec.config import ConfigError, apply_overrides, dump_yaml, from_dict, load_config, to_dict


@dataclass
class Render:
    width: int = field(default=320, metadata={"min": 16, "max": 8192})
    height: int = 240
    msaa: bool = False
    backend: Literal["egl", "osmesa", "auto"] = "auto"


@dataclass
class Top:
    name: str = "x"
    render: Render = field(default_factory=Render)
    distances: list[float] = field(default_factory=lambda: [2.0, 26.0])
    seed: int | None = None


def _write(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_load_with_inheritance_and_overrides(tmp_path):
    _write(tmp_path, "base.yaml", "name: base\nrender:\n  width: 640\n  height: 480\n")
    child = _write(tmp_path, "child.yaml", "inherit: base.yaml\nrender:\n  height: 360\n")
    cfg = load_config(child, Top, ["render.msaa=true", "distances=[1, 2.5]", "seed=7"])
    assert cfg.name == "base" and cfg.render.width == 640 and cfg.render.height == 360
    assert cfg.render.msaa is True and cfg.distances == [1.0, 2.5] and cfg.seed == 7
    assert to_dict(cfg)["render"] == {"width": 640, "height": 360, "msaa": True, "backend": "auto"}
    assert "width: 640" in dump_yaml(cfg)


@pytest.mark.parametrize(
    "text,key,message",
    [
        ("render:\n  widht: 5\n", "render.widht", "unknown key"),
        ("render:\n  width: wide\n", "render.width", "expected an integer"),
        ("render:\n  width: 4\n", "render.width", "below the minimum 16"),
        ("render:\n  backend: vulkan\n", "render.backend", "must be one of"),
        ("render:\n  msaa: 1\n", "render.msaa", "expected true/false"),
        ("distances: [1, x]\n", r"distances\[1\]", "expected a number"),
        ("render: 5\n", "render", "must be a mapping"),
    ],
)
def test_errors_name_file_and_key(tmp_path, text, key, message):
    p = _write(tmp_path, "c.yaml", text)
    with pytest.raises(ConfigError, match=rf"{p}: {key}: .*{message}"):
        load_config(p, Top)


def test_override_errors_name_the_key(tmp_path):
    p = _write(tmp_path, "c.yaml", "name: a\n")
    with pytest.raises(ConfigError, match="render.height: expected an integer"):
        load_config(p, Top, ["render.height=tall"])
    with pytest.raises(ConfigError, match="expected key.path=value"):
        load_config(p, Top, ["render.height"])
    with pytest.raises(ConfigError, match="name: is not a section"):
        apply_overrides({"name": "a"}, ["name.x=1"])


def test_yaml_errors_and_cycles(tmp_path):
    p = _write(tmp_path, "bad.yaml", "render: [\n")
    with pytest.raises(ConfigError, match="invalid YAML at line"):
        load_config(p, Top)
    _write(tmp_path, "a.yaml", "inherit: b.yaml\n")
    _write(tmp_path, "b.yaml", "inherit: a.yaml\n")
    with pytest.raises(ConfigError, match="inheritance cycle"):
        load_config(tmp_path / "a.yaml", Top)
    with pytest.raises(FileNotFoundError, match="missing.yaml"):
        load_config(tmp_path / "missing.yaml", Top)


def test_safe_load_refuses_python_objects(tmp_path):
    p = _write(tmp_path, "evil.yaml", "name: !!python/object/apply:os.system ['true']\n")
    with pytest.raises(ConfigError, match="invalid YAML"):
        load_config(p, Top)


def test_from_dict_required_and_optional():
    @dataclass
    class Need:
        path: str

    with pytest.raises(ConfigError, match="path: required key is missing"):
        from_dict({}, Need, source="x.yaml")
    assert from_dict({"seed": None}, Top).seed is None


def test_override_list_items():
    data = {"train": [{"path": "a"}, {"path": "b"}], "n": 1}
    out = apply_overrides(data, ["train.1.path=c", "train.-2.path=z"])
    assert out["train"] == [{"path": "z"}, {"path": "c"}]
    assert data["train"] == [{"path": "a"}, {"path": "b"}], "the input is not modified"
    assert apply_overrides(data, ["train.2.path=x"])["train"][2] == {"path": "x"}, "one past the end appends"
    with pytest.raises(ConfigError, match=r"train.3: list index out of range \(the list has 2 items\)"):
        apply_overrides(data, ["train.3.path=x"])
    with pytest.raises(ConfigError, match="n: is not a section"):
        apply_overrides(data, ["n.x=1"])
