"""The body-model registry (simgen.humanoid.bodies): its entries are their providers' own functions, one list of
names serves the config and the command line, and a third model is one folder plus one entry (a toy body that
renders as a labelled dataset)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from pedrec.config import ConfigError
from pedrec.dataset.reader import DatasetReader
from simgen.commands.retarget_cmd import body_for
from simgen.humanoid.bodies import (
    BODY_MODELS,
    body_from_dict,
    body_model,
    body_to_dict,
    default_body,
    model_of,
    skeleton_of,
)
from simgen.humanoid.bodies.anny import AnnyBody, add_anny_visuals, anny_look, anny_skeleton, sample_anny_body
from simgen.humanoid.bodies.lofted import (
    BodyParams,
    add_lofted_visuals,
    lofted_skeleton,
    sample_appearance,
    sample_body,
)
from simgen.humanoid.mjcf import actor_spec
from simgen.humanoid.skeleton import add_skeleton
from simgen.scene.scenario_config import load_scenario
from tests.simgen.humanoid.toy import TOY, ToyBody


def _mjb(spec) -> bytes:
    """The compiled model's bytes (MJB): textures included, which MJCF text cannot hold."""
    import mujoco

    model = spec.compile()
    buf = np.empty(mujoco.mj_sizeModel(model), np.uint8)
    mujoco.mj_saveModel(model, None, buf)
    return buf.tobytes()


def _direct_spec(skeleton, add_visuals, body, appearance):
    import mujoco

    spec = mujoco.MjSpec()
    spec.compiler.degree = False
    spec.modelname = "humanoid"
    add_visuals(spec, add_skeleton(spec, skeleton(body)), body, appearance)
    return spec


@pytest.mark.parametrize(("name", "sample", "look", "skeleton", "visuals"), [
    ("lofted", sample_body, lambda seed, body: sample_appearance(seed), lofted_skeleton, add_lofted_visuals),
    ("anny", sample_anny_body, anny_look, anny_skeleton, add_anny_visuals),
])
def test_the_registry_path_builds_what_the_provider_builds(name, sample, look, skeleton, visuals):
    """Drawing through the registry (as the planners do) and building through it (as mjcf does) gives the same
    bodies, appearances and compiled MuJoCo models as calling the provider directly."""
    model = body_model(name)
    body = model.sample_body(11)
    assert body == sample(11) and model_of(body) is model
    appearance = model.sample_appearance(5, body)
    assert appearance == look(5, body)
    assert _mjb(actor_spec(body, appearance)) == _mjb(_direct_spec(skeleton, visuals, body, look(5, body)))
    assert skeleton_of(body) == skeleton(body)
    assert body_from_dict(json.loads(json.dumps(body_to_dict(body)))) == body


def test_defaults_and_unnamed_dicts():
    assert default_body() == BodyParams() and body_for(None, "anny") == AnnyBody()
    assert body_for(3, "lofted") == sample_body(3) and body_for(3, "anny") == sample_anny_body(3)
    assert "model" not in body_to_dict(BodyParams())  # lofted dicts were written without one: still read as lofted
    assert body_from_dict(body_to_dict(BodyParams(height=1.6))) == BodyParams(height=1.6)
    assert body_to_dict(AnnyBody())["model"] == "anny"


def test_unknown_names_and_types_are_named():
    with pytest.raises(ValueError, match="unknown body model 'giraffe'; known: anny, lofted"):
        body_model("giraffe")
    with pytest.raises(TypeError, match="unknown body type ToyBody"):
        skeleton_of(ToyBody())
    with pytest.raises(ConfigError, match=r"humanoid.body_model: must be one of \['anny', 'lofted'\], got 'toy'"):
        load_scenario("circle", ["humanoid.body_model=toy"])


TINY = ["shards=1", "episodes_per_shard=1", "frames_per_episode=2", "render.width=160", "render.height=120",
        "actors.count=[2, 2]", "camera.distance_m=[4, 5]", "environment.props={}", "environment.buildings=0",
        "labels.min_visible_pixels=20"]


def test_a_third_body_model_is_one_folder_and_one_entry(monkeypatch, tmp_path):
    """The toy model (tests/simgen/humanoid/toy) registered as one entry: the scenario config accepts it, the
    planners draw its bodies and colours, the humanoid builder takes its visuals, and a render labels them."""
    from simgen.generate.job import run_render

    monkeypatch.setitem(BODY_MODELS, TOY.name, TOY)
    cfg = load_scenario("circle", [*TINY, "humanoid.body_model=toy"])
    run_render(cfg, 2, tmp_path / "toy", quiet=True)
    reader = DatasetReader(tmp_path / "toy")
    heights = reader.read_field("persons/body_height")
    assert len(heights) >= 2 and np.all((heights >= 1500) & (heights <= 1900))  # the toy's own heights (mm)
    visible = reader.read_field("persons/joint_in_frame") & ~reader.read_field("persons/joint_occluded")
    visible &= ~reader.read_field("persons/joint_self_occluded")
    assert visible.sum(axis=1).max() >= 10  # its primitives show the joints like any body's surface
    assert np.all(reader.read_field("persons/bbox")[:, 2:] > 0)  # the visible boxes come from its pixels
    img = reader.image(0)
    assert img.shape == (120, 160, 3) and img.std() > 5
    assert body_from_dict(body_to_dict(ToyBody(1.65))) == ToyBody(1.65)
