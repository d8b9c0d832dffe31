"""A TensorFlow Lite model as a PyTorch module: the graph runs as torch ops, its weights are trainable parameters.

Two halves, so that the architecture does not need the .tflite file:
- :func:`read_graph_spec` parses a .tflite flatbuffer (with the pure-Python ``tflite`` package, no TensorFlow) into a
  :class:`GraphSpec`: the operators in execution order, their options and tensor wiring, and the shapes of their
  weights. A spec round-trips through a plain dict (JSON), so a model definition can ship it without the file.
- :class:`TFLiteGraph` builds torch modules from a spec (random weights) and runs them; :func:`read_weights` and
  :meth:`TFLiteGraph.load_tflite_weights` copy the file's weights in (float16 weights are dequantised).

Tensors are kept channels-first (N, C, H, W) inside; TFLite's NHWC shapes and weight layouts are converted once.
Only the float operators that pose networks of the MediaPipe family use are supported; any other operator is a
ValueError naming it. Padding ``SAME`` follows TensorFlow (the extra pixel, if any, goes after), computed from the
input size at run time, so other input sizes than the file's work wherever the graph allows.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from pedrec.errors import InputError

SUPPORTED_OPS = ("CONV_2D", "DEPTHWISE_CONV_2D", "ADD", "PAD", "RESIZE_BILINEAR", "RESHAPE", "MAX_POOL_2D",
                 "AVERAGE_POOL_2D", "LOGISTIC", "RELU", "RELU6")
_ACTIVATIONS = {0: None, 1: "relu", 3: "relu6"}  # tflite ActivationFunctionType; others are refused


@dataclass
class OpSpec:
    """One operator: its type, the ids of its input / output tensors, and its options.

    ``params`` maps a parameter name (weight, bias) to its torch-layout shape; ``source`` to the id of the file's
    tensor that holds it (after dequantisation), so weights can be copied in order.
    """

    op: str
    inputs: list[int]
    outputs: list[int]
    options: dict[str, Any] = field(default_factory=dict)
    params: dict[str, list[int]] = field(default_factory=dict)
    source: dict[str, int] = field(default_factory=dict)


@dataclass
class GraphSpec:
    """A graph: operators in execution order, input and output tensor ids, and the names and shapes of tensors."""

    ops: list[OpSpec]
    inputs: list[int]
    outputs: list[int]
    names: dict[int, str]
    shapes: dict[int, list[int]]  # NHWC as in the file

    def tensor_id(self, name: str) -> int:
        """The id of the tensor whose name, or the first ';'-separated part of it, is `name`."""
        for tid, full in self.names.items():
            if full == name or full.split(";")[0] == name:
                return tid
        raise KeyError(f"no tensor named {name!r} in the graph")

    def pruned(self, outputs: Sequence[int]) -> GraphSpec:
        """The sub-graph that computes `outputs` (operators that feed none of them are dropped)."""
        needed = set(outputs)
        kept: list[OpSpec] = []
        for op in reversed(self.ops):
            if needed & set(op.outputs):
                kept.append(op)
                needed |= {i for i in op.inputs if i >= 0}
        kept.reverse()
        return GraphSpec(kept, list(self.inputs), list(outputs), dict(self.names), dict(self.shapes))

    def compact(self) -> GraphSpec:
        """The same graph with names and shapes kept only for tensors the operators use, names cut to their first
        ';'-separated part (TFLite joins the names of fused layers)."""
        used = set(self.inputs) | set(self.outputs)
        for op in self.ops:
            used |= {i for i in op.inputs if i >= 0} | set(op.outputs)
        return GraphSpec(list(self.ops), list(self.inputs), list(self.outputs),
                         {i: self.names[i].split(";")[0] for i in sorted(used)},
                         {i: self.shapes[i] for i in sorted(used)})

    def to_dict(self) -> dict[str, Any]:
        """Plain containers for JSON."""
        return {
            "ops": [vars(op) for op in self.ops],
            "inputs": self.inputs,
            "outputs": self.outputs,
            "names": {str(k): v for k, v in self.names.items()},
            "shapes": {str(k): v for k, v in self.shapes.items()},
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> GraphSpec:
        """Inverse of :meth:`to_dict`."""
        return cls(
            ops=[OpSpec(**op) for op in data["ops"]],
            inputs=[int(i) for i in data["inputs"]],
            outputs=[int(i) for i in data["outputs"]],
            names={int(k): v for k, v in data["names"].items()},
            shapes={int(k): [int(s) for s in v] for k, v in data["shapes"].items()},
        )


def _load_model(path: Path) -> Any:
    try:
        import tflite
    except ImportError:
        raise InputError(f"{path}: reading a .tflite file needs the 'tflite' package (pip install tflite)",
                         path=path) from None
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise InputError(f"{path}: cannot read ({exc.strerror or exc})", path=path) from None
    if len(data) < 8 or data[4:8] != b"TFL3":
        raise InputError(f"{path}: not a TFLite model (no TFL3 identifier)", path=path)
    try:
        model = tflite.Model.GetRootAsModel(data, 0)
        if model.SubgraphsLength() < 1:
            raise ValueError("no subgraph")
        model.Subgraphs(0).OperatorsLength()
    except Exception as exc:  # noqa: BLE001 - flatbuffers raises anything on a truncated buffer
        raise InputError(f"{path}: corrupt or truncated TFLite model ({type(exc).__name__})", path=path) from None
    return model


def _op_names() -> dict[int, str]:
    import tflite

    return {v: k for k, v in vars(tflite.BuiltinOperator).items() if not k.startswith("_")}


def _options(op: Any, cls: Any) -> Any:
    table = op.BuiltinOptions()
    opts = cls()
    opts.Init(table.Bytes, table.Pos)
    return opts


def _activation(code: int, where: str) -> str | None:
    if code not in _ACTIVATIONS:
        raise ValueError(f"{where}: fused activation {code} is not supported")
    return _ACTIVATIONS[code]


def _buffer(model: Any, graph: Any, tid: int, path: Path) -> np.ndarray | None:
    """The constant data of tensor `tid` as a numpy array in its file shape, or None for a run-time tensor."""
    t = graph.Tensors(tid)
    buf = model.Buffers(t.Buffer())
    if buf is None or buf.DataLength() == 0:
        return None
    dtypes = {0: np.float32, 1: np.float16, 2: np.int32, 4: np.int64}
    if t.Type() not in dtypes:
        raise InputError(f"{path}: tensor {tid} has unsupported type {t.Type()}", path=path)
    raw = buf.DataAsNumpy().tobytes()
    shape = [int(s) for s in t.ShapeAsNumpy()] if t.ShapeLength() else []
    arr = np.frombuffer(raw, dtype=dtypes[t.Type()])
    expected = int(np.prod(shape)) if shape else 1
    if arr.size != expected:
        raise InputError(f"{path}: tensor {tid} holds {arr.size} values for shape {shape} (corrupt file)", path=path)
    return arr.reshape(shape)


class _Constants:
    """The constant tensors of a graph, decoded on first use (a file's unused tensors may be of types not read here)."""

    def __init__(self, model: Any, graph: Any, path: Path) -> None:
        self.model, self.graph, self.path = model, graph, path
        self.values: dict[int, np.ndarray] = {}
        self.dequantized: dict[int, int] = {}  # output tensor id -> the constant it dequantises

    def get(self, tid: int) -> np.ndarray | None:
        if tid in self.dequantized:
            src = self[self.dequantized[tid]]
            return src.astype(np.float32)
        if tid not in self.values:
            arr = _buffer(self.model, self.graph, tid, self.path)
            if arr is None:
                return None
            self.values[tid] = arr
        return self.values[tid]

    def __getitem__(self, tid: int) -> np.ndarray:
        arr = self.get(tid)
        if arr is None:
            raise InputError(f"{self.path}: tensor {tid} should be constant but has no data", path=self.path)
        return arr

    def dequantize(self, src: int, dst: int, where: str) -> None:
        if self.graph.Tensors(src).Buffer() == 0:
            raise ValueError(f"{where}: only constant tensors can be dequantised")
        self.dequantized[dst] = src


def _parse(path: Path) -> tuple[GraphSpec, _Constants]:
    """Spec and constants (dequantised to float32, keyed by the id of the tensor the graph uses) of a file."""
    import tflite

    model = _load_model(path)
    graph = model.Subgraphs(0)
    opnames = _op_names()
    codes = []
    for i in range(model.OperatorCodesLength()):
        c = model.OperatorCodes(i)
        codes.append(opnames.get(max(c.BuiltinCode(), c.DeprecatedBuiltinCode()), "CUSTOM"))
    names = {i: graph.Tensors(i).Name().decode() for i in range(graph.TensorsLength())}
    shapes = {i: [int(s) for s in graph.Tensors(i).ShapeAsNumpy()] if graph.Tensors(i).ShapeLength() else []
              for i in range(graph.TensorsLength())}
    consts = _Constants(model, graph, path)
    ops: list[OpSpec] = []
    for k in range(graph.OperatorsLength()):
        op = graph.Operators(k)
        kind = codes[op.OpcodeIndex()]
        ins = [int(i) for i in op.InputsAsNumpy()] if op.InputsLength() else []
        outs = [int(i) for i in op.OutputsAsNumpy()]
        where = f"{path}: operator {k} ({kind})"
        if kind == "DEQUANTIZE":
            consts.dequantize(ins[0], outs[0], where)
            continue
        if kind not in SUPPORTED_OPS:
            raise ValueError(f"{where}: operator not supported (supported: {', '.join(SUPPORTED_OPS)})")
        spec = OpSpec(kind, [], outs)
        if kind in ("CONV_2D", "DEPTHWISE_CONV_2D"):
            cls = tflite.Conv2DOptions if kind == "CONV_2D" else tflite.DepthwiseConv2DOptions
            o = _options(op, cls)
            w = consts.get(ins[1])
            if w is None:
                raise ValueError(f"{where}: the weights are not constant")
            if kind == "CONV_2D":  # (out, kh, kw, in) -> (out, in, kh, kw)
                wshape = [w.shape[0], w.shape[3], w.shape[1], w.shape[2]]
                groups = 1
            else:  # (1, kh, kw, out) -> (out, 1, kh, kw), one group per input channel
                in_ch = shapes[ins[0]][3]
                wshape = [w.shape[3], 1, w.shape[1], w.shape[2]]
                groups = in_ch
            spec.options = {
                "stride": [o.StrideH(), o.StrideW()],
                "dilation": [o.DilationHFactor(), o.DilationWFactor()],
                "same": o.Padding() == 0,
                "activation": _activation(o.FusedActivationFunction(), where),
                "groups": groups,
            }
            spec.inputs = [ins[0]]
            spec.params = {"weight": wshape}
            spec.source = {"weight": ins[1]}
            if len(ins) > 2 and ins[2] >= 0:
                spec.params["bias"] = [wshape[0]]
                spec.source["bias"] = ins[2]
        elif kind == "ADD":
            spec.inputs = ins
            spec.options = {"activation": _activation(_options(op, tflite.AddOptions).FusedActivationFunction(),
                                                      where)}
        elif kind == "PAD":
            pads = consts[ins[1]].astype(int)  # NHWC (4, 2)
            spec.inputs = [ins[0]]
            spec.options = {"pads": pads.tolist()}
        elif kind == "RESIZE_BILINEAR":
            o = _options(op, tflite.ResizeBilinearOptions)
            if not o.HalfPixelCenters() and not o.AlignCorners():
                raise ValueError(f"{where}: legacy bilinear resize (no half-pixel centres) is not supported")
            size = consts[ins[1]].astype(int).tolist()
            in_hw = shapes[ins[0]][1:3]
            spec.inputs = [ins[0]]
            spec.options = {"scale": [size[0] / in_hw[0], size[1] / in_hw[1]], "align_corners": bool(o.AlignCorners())}
        elif kind == "RESHAPE":
            spec.inputs = [ins[0]]
            spec.options = {"shape": shapes[outs[0]]}
        elif kind in ("MAX_POOL_2D", "AVERAGE_POOL_2D"):
            o = _options(op, tflite.Pool2DOptions)
            spec.inputs = [ins[0]]
            spec.options = {
                "kernel": [o.FilterHeight(), o.FilterWidth()],
                "stride": [o.StrideH(), o.StrideW()],
                "same": o.Padding() == 0,
                "activation": _activation(o.FusedActivationFunction(), where),
            }
        else:  # LOGISTIC, RELU, RELU6
            spec.inputs = [ins[0]]
        ops.append(spec)
    inputs = [int(i) for i in graph.InputsAsNumpy()]
    outputs = [int(i) for i in graph.OutputsAsNumpy()]
    return GraphSpec(ops, inputs, outputs, names, shapes), consts


def read_graph_spec(path: str | Path) -> GraphSpec:
    """The :class:`GraphSpec` of a .tflite file (InputError naming the file when it is not a readable model)."""
    return _parse(Path(path))[0]


def read_weights(path: str | Path, spec: GraphSpec) -> dict[str, torch.Tensor]:
    """The weights of a .tflite file for the modules of `spec`, as a state dict of :class:`TFLiteGraph`.

    The file must hold the same graph: an operator list or a weight shape that differs is an InputError naming
    the file and the first operator that does not match."""
    path = Path(path)
    try:
        file_spec, consts = _parse(path)
    except ValueError as exc:
        if isinstance(exc, InputError):
            raise
        raise InputError(f"{path}: not the expected architecture ({str(exc).removeprefix(f'{path}: ')})",
                         path=path) from None
    by_output = {op.outputs[0]: op for op in file_spec.ops}
    state: dict[str, torch.Tensor] = {}
    for k, op in enumerate(spec.ops):
        if not op.params:
            continue
        theirs = by_output.get(op.outputs[0])
        if theirs is None or theirs.op != op.op or theirs.params != op.params:
            found = "missing" if theirs is None else f"{theirs.op} {theirs.params}"
            raise InputError(f"{path}: not the expected architecture: operator {k} ({op.op} {op.params}) is {found} "
                             "in the file", path=path)
        for name, shape in op.params.items():
            arr = consts[theirs.source[name]]
            if name == "weight":
                arr = arr.transpose(3, 0, 1, 2) if op.op == "DEPTHWISE_CONV_2D" else arr.transpose(0, 3, 1, 2)
            tensor = torch.from_numpy(np.ascontiguousarray(arr, dtype=np.float32))
            state[f"layers.{k}.{name}"] = tensor.reshape(shape)
    return state


def _same_pad(size: int, kernel: int, stride: int, dilation: int) -> tuple[int, int]:
    out = -(-size // stride)
    total = max((out - 1) * stride + (kernel - 1) * dilation + 1 - size, 0)
    return total // 2, total - total // 2


def _act(x: torch.Tensor, activation: str | None) -> torch.Tensor:
    if activation == "relu6":
        return F.relu6(x)
    if activation == "relu":
        return F.relu(x)
    return x


class _Conv(nn.Module):
    def __init__(self, spec: OpSpec) -> None:
        super().__init__()
        o = spec.options
        self.stride, self.dilation, self.same = tuple(o["stride"]), tuple(o["dilation"]), o["same"]
        self.groups, self.activation = o["groups"], o["activation"]
        self.weight = nn.Parameter(torch.empty(spec.params["weight"]))
        self.bias = nn.Parameter(torch.zeros(spec.params["bias"])) if "bias" in spec.params else None
        nn.init.kaiming_normal_(self.weight, mode="fan_out", nonlinearity="relu")

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        if self.same:
            kh, kw = self.weight.shape[2:]
            top, bottom = _same_pad(x.shape[2], kh, self.stride[0], self.dilation[0])
            left, right = _same_pad(x.shape[3], kw, self.stride[1], self.dilation[1])
            if top or bottom or left or right:
                x = F.pad(x, (left, right, top, bottom))
        y = F.conv2d(x, self.weight, self.bias, self.stride, 0, self.dilation, self.groups)
        return _act(y, self.activation)


class _Pool(nn.Module):
    def __init__(self, spec: OpSpec) -> None:
        super().__init__()
        o = spec.options
        self.kernel, self.stride, self.same, self.activation = tuple(o["kernel"]), tuple(o["stride"]), o["same"], \
            o["activation"]
        self.max = spec.op == "MAX_POOL_2D"

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        if self.same:
            top, bottom = _same_pad(x.shape[2], self.kernel[0], self.stride[0], 1)
            left, right = _same_pad(x.shape[3], self.kernel[1], self.stride[1], 1)
            if top or bottom or left or right:
                # TF excludes padding from a max (and from an average's count): pad with -inf / count by a mask
                x = F.pad(x, (left, right, top, bottom), value=float("-inf") if self.max else 0.0)
                if not self.max:
                    ones = F.pad(torch.ones_like(x[:, :1, top:x.shape[2] - bottom, left:x.shape[3] - right]),
                                 (left, right, top, bottom))
                    y = F.avg_pool2d(x, self.kernel, self.stride) / F.avg_pool2d(ones, self.kernel, self.stride)
                    return _act(y, self.activation)
        pool = F.max_pool2d if self.max else F.avg_pool2d
        return _act(pool(x, self.kernel, self.stride), self.activation)


class _Add(nn.Module):
    def __init__(self, spec: OpSpec) -> None:
        super().__init__()
        self.activation = spec.options["activation"]

    def forward(self, a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
        return _act(a + b, self.activation)


class _Pad(nn.Module):
    def __init__(self, spec: OpSpec) -> None:
        super().__init__()
        (n0, n1), (h0, h1), (w0, w1), (c0, c1) = spec.options["pads"]
        if n0 or n1 or c0 or c1:
            raise ValueError("PAD: only spatial padding is supported")
        self.pads = (w0, w1, h0, h1)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return F.pad(x, self.pads)


class _Resize(nn.Module):
    def __init__(self, spec: OpSpec) -> None:
        super().__init__()
        self.scale = tuple(spec.options["scale"])
        self.align_corners = spec.options["align_corners"]

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        size = (round(x.shape[2] * self.scale[0]), round(x.shape[3] * self.scale[1]))
        return F.interpolate(x, size=size, mode="bilinear", align_corners=self.align_corners)


class _Reshape(nn.Module):
    def __init__(self, spec: OpSpec) -> None:
        super().__init__()
        self.shape = list(spec.options["shape"])

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        if x.dim() == 4:
            x = x.permute(0, 2, 3, 1)  # back to NHWC, whose element order the target shape assumes
        y = x.reshape([x.shape[0], *self.shape[1:]])
        return y.permute(0, 3, 1, 2) if y.dim() == 4 else y


class _Unary(nn.Module):
    def __init__(self, spec: OpSpec) -> None:
        super().__init__()
        self.fn = {"LOGISTIC": torch.sigmoid, "RELU": F.relu, "RELU6": F.relu6}[spec.op]

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.fn(x)


_MODULES = {"CONV_2D": _Conv, "DEPTHWISE_CONV_2D": _Conv, "ADD": _Add, "PAD": _Pad, "RESIZE_BILINEAR": _Resize,
            "RESHAPE": _Reshape, "MAX_POOL_2D": _Pool, "AVERAGE_POOL_2D": _Pool, "LOGISTIC": _Unary,
            "RELU": _Unary, "RELU6": _Unary}


class TFLiteGraph(nn.Module):
    """The operators of a :class:`GraphSpec` as torch modules (``layers.<k>``), run in order.

    forward: (B, C, H, W) float input (the file's NHWC input, channels first) -> a tuple of the spec's outputs,
    4-D ones channels first.
    """

    def __init__(self, spec: GraphSpec) -> None:
        super().__init__()
        if len(spec.inputs) != 1:
            raise ValueError(f"TFLiteGraph: graphs with one input only, got {len(spec.inputs)}")
        self.spec = spec
        unknown = sorted({op.op for op in spec.ops} - set(_MODULES))
        if unknown:
            raise ValueError(f"TFLiteGraph: operator {unknown[0]} is not supported (supported: "
                             f"{', '.join(SUPPORTED_OPS)})")
        self.layers = nn.ModuleList(_MODULES[op.op](op) for op in spec.ops)
        self._wiring = [(op.inputs, op.outputs[0]) for op in spec.ops]
        last_use: dict[int, int] = {}
        for k, (ins, _) in enumerate(self._wiring):
            for i in ins:
                last_use[i] = k
        keep = set(spec.outputs)
        # tensors that can be dropped after operator k (memory: a graph holds many large maps)
        self._free = [[i for i in ins if last_use.get(i) == k and i not in keep] for k, (ins, _) in
                      enumerate(self._wiring)]

    def forward(self, x: torch.Tensor) -> tuple[torch.Tensor, ...]:
        env: dict[int, torch.Tensor] = {self.spec.inputs[0]: x}
        for layer, (ins, out), free in zip(self.layers, self._wiring, self._free, strict=True):
            env[out] = layer(*(env[i] for i in ins))
            for i in free:
                env.pop(i, None)
        return tuple(env[i] for i in self.spec.outputs)

    def load_tflite_weights(self, path: str | Path) -> int:
        """Copy the weights of a .tflite file of this graph into the modules; returns the number of tensors."""
        state = read_weights(path, self.spec)
        own = self.state_dict()
        if set(state) != set(own):
            missing = sorted(set(own) - set(state))[:3]
            raise InputError(f"{path}: not the expected architecture: no weights for {missing}", path=Path(path))
        self.load_state_dict(state, strict=True)
        return len(state)
