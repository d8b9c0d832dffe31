"""PedRecNet in PyTorch: backbones, heads, read-outs, model, losses, checkpoints, pretrained loading."""

from pedrec.nn.config import ModelConfig
from pedrec.nn.losses import PedRecLoss
from pedrec.nn.model import PedRecNet, PedRecOutput, build_model, count_parameters

__all__ = ["ModelConfig", "PedRecLoss", "PedRecNet", "PedRecOutput", "build_model", "count_parameters"]
