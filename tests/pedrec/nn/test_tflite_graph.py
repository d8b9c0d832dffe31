"""pedrec.nn.tflite_graph and BlazePose's graph: the torch port matches TFLite's own interpreter on the wheel's file."""

from __future__ import annotations

import json

import cv2
import numpy as np
import pytest
import torch

from pedrec.errors import InputError
from pedrec.nn.backbones import blazepose
from pedrec.nn.tflite_graph import SUPPORTED_OPS, GraphSpec, TFLiteGraph, read_graph_spec, read_weights
from tests.conftest import REPO_ROOT

PHOTO = REPO_ROOT / "scenes" / "assets" / "photos" / "single" / "beam.jpg"


def _input(path) -> np.ndarray:
    """(256, 256, 3) RGB in [0, 1], as BlazePose takes it."""
    image = cv2.imread(str(path))
    assert image is not None, path
    return cv2.resize(image[:, :, ::-1], (256, 256), interpolation=cv2.INTER_AREA).astype(np.float32) / 255.0


def _litert(x: np.ndarray) -> dict[str, np.ndarray]:
    from ai_edge_litert.interpreter import Interpreter

    it = Interpreter(model_path=str(blazepose.weights_file()))
    it.allocate_tensors()
    it.set_tensor(it.get_input_details()[0]["index"], x[None])
    it.invoke()
    return {o["name"]: it.get_tensor(o["index"]) for o in it.get_output_details()}


def _check_against_litert(x: np.ndarray) -> None:
    ref = _litert(x)
    net = blazepose.landmark_network()
    with torch.no_grad():
        landmarks, world, flag, heatmaps = net(torch.from_numpy(x).permute(2, 0, 1)[None])
    # landmarks are input pixels (0..256; 0.02 px apart at most: float32 sums in another order), world landmarks
    # metres (1 mm), heatmaps logits of tens
    np.testing.assert_allclose(landmarks.numpy(), ref["Identity"].reshape(1, 39, 5), atol=2e-2)
    np.testing.assert_allclose(world.numpy(), ref["Identity_4"].reshape(1, 39, 3), atol=1e-3)
    np.testing.assert_allclose(flag.numpy(), ref["Identity_1"].reshape(1), atol=1e-4)
    np.testing.assert_allclose(heatmaps.numpy(), ref["Identity_3"].transpose(0, 3, 1, 2), atol=1e-3)


def test_blazepose_port_matches_tflite_interpreter_on_a_shipped_photo():
    _check_against_litert(_input(PHOTO))


def test_blazepose_port_matches_tflite_interpreter_on_a_person(shared_data):
    """On a photographed person the landmarks are a real pose (pose flag high), and still match."""
    persons = json.loads((shared_data / "real_persons" / "persons.json").read_text())
    p = persons[0]
    image = cv2.imread(str(shared_data / "real_persons" / p["image"]))[:, :, ::-1]
    x, y, w, h = p["bbox"]
    side = 1.25 * max(w, h)
    cx, cy = x + w / 2, y + h / 2
    affine = np.array([[256 / side, 0, 128 - cx * 256 / side], [0, 256 / side, 128 - cy * 256 / side]])
    crop = cv2.warpAffine(np.ascontiguousarray(image), affine, (256, 256), flags=cv2.INTER_LINEAR).astype(np.float32)
    _check_against_litert(crop / 255.0)
    with torch.no_grad():
        _, _, flag, _ = blazepose.landmark_network()(torch.from_numpy(crop / 255.0).permute(2, 0, 1)[None])
    assert float(flag) > 0.9


def test_shipped_spec_is_the_wheels_graph():
    """data/blazepose_full.json is what tools/make_blazepose_spec.py writes from the installed wheel."""
    from tools.make_blazepose_spec import spec_text

    assert blazepose.SPEC_FILE.read_text() == spec_text(blazepose.weights_file())
    spec = blazepose.graph_spec()
    assert GraphSpec.from_dict(json.loads(json.dumps(spec.to_dict()))) == spec
    ops = {op.op for op in spec.ops}
    assert {"CONV_2D", "DEPTHWISE_CONV_2D", "ADD", "RESIZE_BILINEAR", "MAX_POOL_2D"} <= ops


def test_every_weight_of_the_file_fills_the_graph():
    spec = blazepose.graph_spec()
    graph = TFLiteGraph(spec)
    n = graph.load_tflite_weights(blazepose.weights_file())
    assert n == len(graph.state_dict()) == 192
    assert sum(p.numel() for p in graph.parameters()) == 3_169_489


def test_pruned_graph_runs_only_what_its_outputs_need():
    spec = blazepose.graph_spec()
    features = spec.tensor_id(blazepose.FEATURES)
    pruned = spec.pruned([features])
    assert 0 < len(pruned.ops) < len(spec.ops)
    assert not any(op.outputs[0] == spec.tensor_id(blazepose.LANDMARKS) for op in pruned.ops)
    out = TFLiteGraph(pruned)(torch.zeros(1, 3, 256, 192))[0]
    assert out.shape == (1, 48, 64, 48)  # another input size works: SAME padding follows the input


def test_bad_files_are_one_line_errors_naming_the_file(tmp_path):
    good = blazepose.weights_file().read_bytes()
    truncated = tmp_path / "truncated.tflite"
    truncated.write_bytes(good[: len(good) // 3])
    junk = tmp_path / "junk.tflite"
    junk.write_bytes(b"not a model at all")
    for path in (truncated, junk, tmp_path / "missing.tflite"):
        with pytest.raises(InputError) as err:
            read_graph_spec(path)
        assert str(path) in str(err.value) and "\n" not in str(err.value)
    # another network's file (the pose detector in the same wheel): the wrong architecture, named
    detector = blazepose.weights_file().parent.parent / "pose_detection" / "pose_detection.tflite"
    with pytest.raises(InputError, match="not the expected architecture"):
        read_weights(detector, blazepose.graph_spec())


def test_unsupported_operator_is_named(tmp_path):
    spec = blazepose.graph_spec()
    bad = spec.to_dict()
    bad["ops"][0]["op"] = "SOFTMAX"
    with pytest.raises(ValueError, match="operator SOFTMAX is not supported"):
        TFLiteGraph(GraphSpec.from_dict(bad))
    # the changed copy stays the caller's: the next spec builds (the parsed spec is cached)
    assert {op.op for op in blazepose.graph_spec().ops} <= set(SUPPORTED_OPS)
    TFLiteGraph(blazepose.graph_spec())
