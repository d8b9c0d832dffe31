"""BlazePose GHUM full (MediaPipe's pose landmark network) as a backbone, its weights read from the mediapipe wheel.

A prior trained on real photographs of people. The architecture is the graph of ``pose_landmark_full.tflite``
(mediapipe 0.10.14, Apache-2.0), shipped here as a weight-free :class:`pedrec.nn.tflite_graph.GraphSpec`
(``data/blazepose_full.json``, written by ``tools/make_blazepose_spec.py``), so a trained model needs the wheel
only for the prior. The network: an encoder to stride 32, a heatmap decoder back to stride 4 (48 channels, from
which its 39 landmark heatmaps come) and a regression branch down to a 2 x 2 x 288 bottleneck (from which its
landmarks, 3D world landmarks and pose flag come).

As a PedRecNet backbone: the features are the decoder's stride-4 map, the embedding the flattened bottleneck
(1152 values; pooled to 2 x 2 at other input sizes). Its input is RGB in [0, 1]; native size 256 x 256.

:func:`landmark_network` is the whole network (without its segmentation branch), for the off-the-shelf read-out.
"""

from __future__ import annotations

import copy
import json
from functools import cache
from pathlib import Path

import numpy as np
import torch
import torch.nn.functional as F

from pedrec.nn.backbones.base import UNIT, Backbone, BackboneFeatures, BackboneSpec, LoadReport, Prior
from pedrec.nn.tflite_graph import GraphSpec, TFLiteGraph, read_weights
from pedrec.nn.wheels import WheelFile, locate
from pedrec.skeleton import BLAZEPOSE33, blazepose33_matrix

WHEEL = WheelFile("mediapipe", "0.10.14", "mediapipe/modules/pose_landmark/pose_landmark_full.tflite", "Apache-2.0",
                  "pip install --no-deps mediapipe==0.10.14")
SPEC_FILE = Path(__file__).with_name("data") / "blazepose_full.json"
NATIVE_SIZE = (256, 256)

#: Tensors of the graph, by the first part of their TFLite names.
FEATURES = "model_1/model/add_11/add"  # decoder output, stride 4, 48 channels
BOTTLENECK = "model_1/model/re_lu_63/Relu6"  # regression branch, stride 128, 288 channels
HEATMAPS = "Identity_3"  # (64, 64, 39) landmark heatmaps, a 1x1 conv on FEATURES
LANDMARKS = "Identity"  # 39 x (x, y, z, visibility logit, presence logit), x and y in input pixels
POSE_FLAG = "Identity_1"  # probability that a person is in the crop
WORLD = "Identity_4"  # 39 x (x, y, z) metres, origin between the hips, x right, y down, z away from the camera
EMBEDDING_GRID = (2, 2)
NUM_LANDMARKS = 39  # 33 body landmarks and 6 auxiliary ones


@cache
def _shipped_spec() -> GraphSpec:
    return GraphSpec.from_dict(json.loads(SPEC_FILE.read_text()))


def graph_spec() -> GraphSpec:
    """The whole graph (all five outputs), from the shipped spec: a copy of the one parsed once, so that a caller
    changing it changes nothing for the next."""
    return copy.deepcopy(_shipped_spec())


def weights_file() -> Path:
    """pose_landmark_full.tflite inside the installed mediapipe wheel (InputError naming the package if not)."""
    return locate(WHEEL, "model.pretrained: blazepose")


class BlazePoseBackbone(Backbone):
    """Encoder + heatmap decoder + regression branch: (B, 3, H, W) -> stride-4 map (48 ch) and 1152-d embedding."""

    out_stride = 4
    out_channels = 48
    embedding_dim = 288 * EMBEDDING_GRID[0] * EMBEDDING_GRID[1]

    def __init__(self) -> None:
        super().__init__(UNIT)
        spec = graph_spec()
        self.graph = TFLiteGraph(spec.pruned([spec.tensor_id(FEATURES), spec.tensor_id(BOTTLENECK)]))

    def forward_features(self, x: torch.Tensor) -> BackboneFeatures:
        features, bottleneck = self.graph(self.native_input(x))
        if tuple(bottleneck.shape[2:]) != EMBEDDING_GRID:
            bottleneck = F.adaptive_avg_pool2d(bottleneck, EMBEDDING_GRID)
        return BackboneFeatures(features, torch.flatten(bottleneck, 1))

    def stages(self) -> list[tuple[str, list[str]]]:
        return graph_stages(self.graph)

    def load_prior(self, path: Path) -> LoadReport:
        n = self.graph.load_tflite_weights(path)
        names = [f"backbone.graph.{k}" for k in self.graph.state_dict()]
        assert len(names) == n
        return LoadReport(str(path), matched=names)


def graph_stages(graph: TFLiteGraph) -> list[tuple[str, list[str]]]:
    """The graph's parameterised layers grouped into stages, in order: the encoder by output stride (s2 ... s32,
    up to the first upsampling), the decoder (up to the stride-4 features), and the regression branch."""
    spec = graph.spec
    in_h = spec.shapes[spec.inputs[0]][1]
    features = spec.tensor_id(FEATURES)
    stages: dict[str, list[str]] = {}
    phase = "encoder"
    for k, op in enumerate(spec.ops):
        if op.op == "RESIZE_BILINEAR" and phase == "encoder":
            phase = "decoder"
        if op.params:
            if phase == "encoder":
                name = f"s{in_h // spec.shapes[op.outputs[0]][1]}"
            else:
                name = phase
            stages.setdefault(name, []).append(f"graph.layers.{k}.")
        if op.outputs[0] == features:
            phase = "regression"
    return list(stages.items())


def load_blazepose(backbone: Backbone, path: Path) -> LoadReport:
    """The wheel's weights into a :class:`BlazePoseBackbone` (every tensor, shapes checked)."""
    if not isinstance(backbone, BlazePoseBackbone):
        raise TypeError("the blazepose prior loads into a blazepose_full backbone only")
    return backbone.load_prior(path)


class LandmarkNetwork(torch.nn.Module):
    """BlazePose's own outputs on (B, 3, 256, 256) RGB crops in [0, 1]: landmarks (B, 39, 5), world landmarks
    (B, 39, 3), pose flag (B,), heatmaps (B, 39, 64, 64)."""

    def __init__(self) -> None:
        super().__init__()
        spec = graph_spec()
        outs = [spec.tensor_id(n) for n in (LANDMARKS, WORLD, POSE_FLAG, HEATMAPS)]
        self.graph = TFLiteGraph(spec.pruned(outs))

    def forward(self, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]:
        landmarks, world, flag, heatmaps = self.graph(x)
        b = x.shape[0]
        return landmarks.view(b, NUM_LANDMARKS, 5), world.view(b, NUM_LANDMARKS, 3), flag.view(b), heatmaps


def landmark_network(path: Path | None = None) -> LandmarkNetwork:
    """The off-the-shelf network with the wheel's weights (eval mode)."""
    net = LandmarkNetwork()
    net.graph.load_tflite_weights(path or weights_file())
    return net.eval()


def heatmap_conv() -> tuple[int, int]:
    """(index of the heatmap conv in the full graph, its output channels): where a 2D head can take its prior."""
    spec = graph_spec()
    out = spec.tensor_id(HEATMAPS)
    k = next(i for i, op in enumerate(spec.ops) if op.outputs[0] == out)
    return k, spec.ops[k].params["weight"][0]


def read_heatmap_conv(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """The wheel's heatmap conv: weight (39, 48) and bias (39,)."""
    spec = graph_spec()
    k, _ = heatmap_conv()
    state = read_weights(path, GraphSpec([spec.ops[k]], spec.inputs, spec.ops[k].outputs, spec.names, spec.shapes))
    return state["layers.0.weight"][:, :, 0, 0].numpy(), state["layers.0.bias"].numpy()


#: BlazePose's heatmap logits are flat for a softmax over the whole map; scaled by this they peak enough for the
#: 2D soft-argmax (chosen on the COCO train persons of coco_train_mini, a training set: see docs/model.md).
HEATMAP_TEMPERATURE = 3.0


def init_2d_head(model: torch.nn.Module, path: Path) -> list[str]:
    """Fill the 2D head's direct conv from BlazePose's heatmap conv (its landmarks mapped to the PedRec joints,
    :func:`pedrec.skeleton.blazepose33_matrix`, times :data:`HEATMAP_TEMPERATURE`) and zero its block path, so the
    untrained model's 2D joints are BlazePose's heatmap read-out."""
    head = model.head_2d
    if head.direct is None:
        return []
    weight, bias = read_heatmap_conv(path)
    m = blazepose33_matrix()
    n = len(BLAZEPOSE33)
    with torch.no_grad():
        head.direct.weight.copy_(torch.from_numpy(HEATMAP_TEMPERATURE * m @ weight[:n]).float()[:, :, None, None])
        head.direct.bias.copy_(torch.from_numpy(HEATMAP_TEMPERATURE * m @ bias[:n]).float())
    head.zero_block_output()
    return ["head_2d.direct.weight", "head_2d.direct.bias"]


PRIOR = Prior("blazepose", "BlazePose GHUM full pose landmark weights (MediaPipe), trained on real photographs",
              source=f"PyPI wheel {WHEEL.requirement}: {WHEEL.path}", licence=WHEEL.licence,
              locate=weights_file, load=load_blazepose, init_heads=init_2d_head)

SPECS: dict[str, BackboneSpec] = {
    "blazepose_full": BackboneSpec(builder=BlazePoseBackbone, out_channels=48, out_stride=4,
                                   embedding_dim=BlazePoseBackbone.embedding_dim, normalization=UNIT,
                                   native_input_size=NATIVE_SIZE, priors={"blazepose": PRIOR},
                                   description="BlazePose GHUM full (MediaPipe pose landmark network)",
                                   # its regression branch pools down to stride 128
                                   min_input_size=128, files_as="blazepose"),
}
