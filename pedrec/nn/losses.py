"""PedRecNet multi-task loss: masked per-task losses and uncertainty weighting.

Batch contract (all tensors, B = batch size, J = 26; see docs/model.md):
  joints_2d (B, J, 2) [x / W, y / H]      joints_2d_valid (B, J)
  joints_3d (B, J, 3) (mm + 1500) / 3000  joints_3d_valid (B, J)
  visibility (B, J) 0/1                   visibility_supported (B, J)
  body_orientation, head_orientation (B, 2) [theta / 180, phi / 360]
  has_body_theta, has_body_phi, has_head_theta, has_head_phi (B,)
Flags may be bool or 0/1 numbers. Values where a flag is off are ignored (they may be NaN).
"""

from __future__ import annotations

from collections.abc import Mapping

import torch
from torch import nn
from torch.nn import functional as F

from pedrec.codecs import DEFAULT_PHI_SIGMA_DEG, DEFAULT_THETA_SIGMA_DEG
from pedrec.nn.config import ORIENTATION_LOSSES, ModelConfig
from pedrec.nn.model import PedRecOutput
from pedrec.nn.targets import phi_soft_labels, theta_soft_labels

#: Tasks in the order of the learnable sigmas.
TASKS: tuple[str, ...] = ("joints_2d", "joints_3d", "orientation", "visibility")
#: Uncertainty weight factor per task: 1 / (2 s^2) for regression, 1 / s^2 for the visibility classifier.
_TASK_FACTOR: dict[str, float] = {"joints_2d": 0.5, "joints_3d": 0.5, "orientation": 0.5, "visibility": 1.0}
#: Batch keys and their trailing shapes (after B); -1 stands for the joint count.
BATCH_SHAPES: dict[str, tuple[int, ...]] = {
    "joints_2d": (-1, 2),
    "joints_2d_valid": (-1,),
    "joints_3d": (-1, 3),
    "joints_3d_valid": (-1,),
    "visibility": (-1,),
    "visibility_supported": (-1,),
    "body_orientation": (2,),
    "head_orientation": (2,),
    "has_body_theta": (),
    "has_body_phi": (),
    "has_head_theta": (),
    "has_head_phi": (),
}


def check_batch(batch: Mapping[str, torch.Tensor], batch_size: int, num_joints: int) -> None:
    """Raise KeyError / ValueError naming the key when the batch does not follow the contract."""
    for key, tail in BATCH_SHAPES.items():
        if key not in batch:
            raise KeyError(f"loss batch is missing key {key!r} (see docs/model.md for the batch contract)")
        want = (batch_size, *(num_joints if t == -1 else t for t in tail))
        got = tuple(batch[key].shape)
        if got != want:
            raise ValueError(f"loss batch key {key!r} has shape {got}, expected {want}")


def _flag(t: torch.Tensor) -> torch.Tensor:
    return t > 0.5 if t.dtype.is_floating_point else t.bool()


def _clean(target: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
    """Zero the target where the mask is off, so a NaN placeholder cannot leak into values or gradients."""
    while mask.dim() < target.dim():
        mask = mask.unsqueeze(-1)
    return torch.where(mask, target.float(), torch.zeros((), dtype=torch.float32, device=target.device))


def masked_mean(values: torch.Tensor, mask: torch.Tensor) -> torch.Tensor | None:
    """Mean of ``values`` where ``mask`` is set; None when no element is set (the task is skipped)."""
    mask = mask.bool()
    if not bool(mask.any()):
        return None
    zero = torch.zeros((), dtype=values.dtype, device=values.device)
    return torch.where(mask, values, zero).sum() / mask.sum()


def joints_l1(pred: torch.Tensor, target: torch.Tensor, valid: torch.Tensor) -> torch.Tensor | None:
    """L1 over the coordinates of the valid joints: mean |pred - target| over valid (b, j) and coordinates."""
    valid = _flag(valid)
    per_joint = (pred.float() - _clean(target, valid)).abs().mean(dim=-1)
    return masked_mean(per_joint, valid)


def visibility_bce(logits: torch.Tensor, target: torch.Tensor, supported: torch.Tensor) -> torch.Tensor | None:
    """Binary cross-entropy (from logits) on the joints whose visibility the dataset supports."""
    supported = _flag(supported)
    per_joint = F.binary_cross_entropy_with_logits(logits.float(), _clean(target, supported), reduction="none")
    return masked_mean(per_joint, supported)


def circular_l1(pred: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
    """Elementwise circular L1 on values normalised to a period of 1: min(|d|, 1 - |d|)."""
    d = torch.remainder(pred - target, 1.0)
    return torch.minimum(d, 1.0 - d)


def _orientation_masks(batch: Mapping[str, torch.Tensor]) -> tuple[torch.Tensor, torch.Tensor]:
    """(B, 2) [body, head] masks for theta and for phi."""
    theta = torch.stack([_flag(batch["has_body_theta"]), _flag(batch["has_head_theta"])], dim=1)
    phi = torch.stack([_flag(batch["has_body_phi"]), _flag(batch["has_head_phi"])], dim=1)
    return theta, phi


def _orientation_targets(batch: Mapping[str, torch.Tensor]) -> torch.Tensor:
    return torch.stack([batch["body_orientation"], batch["head_orientation"]], dim=1)  # (B, 2, 2)


def orientation_softargmax_l1(
    orientation: torch.Tensor, batch: Mapping[str, torch.Tensor]
) -> tuple[torch.Tensor | None, torch.Tensor | None]:
    """The paper's loss on the read-out (B, 2, 2): L1 for theta, circular L1 for phi -> (theta, phi) losses."""
    theta_mask, phi_mask = _orientation_masks(batch)
    target = _orientation_targets(batch)
    theta_t = _clean(target[..., 0], theta_mask)
    phi_t = _clean(target[..., 1], phi_mask)
    theta = masked_mean((orientation[..., 0].float() - theta_t).abs(), theta_mask)
    phi = masked_mean(circular_l1(orientation[..., 1].float(), phi_t), phi_mask)
    return theta, phi


def _soft_label_kl(logits: torch.Tensor, soft: torch.Tensor) -> torch.Tensor:
    # Cross-entropy minus the soft label's entropy (KL divergence): same gradient, and 0 at a perfect fit.
    return (torch.xlogy(soft, soft) - soft * torch.log_softmax(logits.float(), dim=-1)).sum(dim=-1)


def orientation_bins_ce(
    outputs: PedRecOutput,
    batch: Mapping[str, torch.Tensor],
    phi_sigma_deg: float = DEFAULT_PHI_SIGMA_DEG,
    theta_sigma_deg: float = DEFAULT_THETA_SIGMA_DEG,
) -> tuple[torch.Tensor | None, torch.Tensor | None]:
    """Classification on the bins with soft labels (circular Gaussian for phi, Gaussian for theta).

    Returned per element as KL(soft label || softmax) -> (theta, phi) losses in nats.
    """
    theta_mask, phi_mask = _orientation_masks(batch)
    target = _orientation_targets(batch)
    theta_t = _clean(target[..., 0], theta_mask)
    phi_t = _clean(target[..., 1], phi_mask)
    theta_kl = torch.stack(
        [
            _soft_label_kl(outputs.body_theta_logits, theta_soft_labels(theta_t[:, 0], theta_sigma_deg)),
            _soft_label_kl(outputs.head_theta_logits, theta_soft_labels(theta_t[:, 1], theta_sigma_deg)),
        ],
        dim=1,
    )
    phi_kl = torch.stack(
        [
            _soft_label_kl(outputs.body_phi_logits, phi_soft_labels(phi_t[:, 0], phi_sigma_deg)),
            _soft_label_kl(outputs.head_phi_logits, phi_soft_labels(phi_t[:, 1], phi_sigma_deg)),
        ],
        dim=1,
    )
    return masked_mean(theta_kl, theta_mask), masked_mean(phi_kl, phi_mask)


class PedRecLoss(nn.Module):
    """Masked multi-task loss with learnable uncertainty weighting (Kendall et al., the paper's form).

    total = L_2d / (2 s1^2) + L_3d / (2 s2^2) + L_o / (2 s3^2) + L_vis / s4^2 + log(1 + prod s_i),
    summed over the tasks present in the batch (the product too: an absent task's sigma gets no gradient).
    sigma = exp(log_sigma) keeps it positive. With ``uncertainty=False`` the total is the plain sum.
    L_o = mean of the available of (L_theta, L_phi).
    """

    def __init__(
        self,
        orientation_loss: str = "bins_ce",
        phi_sigma_deg: float = DEFAULT_PHI_SIGMA_DEG,
        theta_sigma_deg: float = DEFAULT_THETA_SIGMA_DEG,
        uncertainty: bool = True,
    ) -> None:
        super().__init__()
        if orientation_loss not in ORIENTATION_LOSSES:
            raise ValueError(f"orientation_loss must be one of {ORIENTATION_LOSSES}, got {orientation_loss!r}")
        self.orientation_loss = orientation_loss
        self.phi_sigma_deg = float(phi_sigma_deg)
        self.theta_sigma_deg = float(theta_sigma_deg)
        self.uncertainty = uncertainty
        self.log_sigma = nn.Parameter(torch.zeros(len(TASKS)), requires_grad=uncertainty)

    @classmethod
    def from_config(cls, config: ModelConfig, uncertainty: bool = True) -> PedRecLoss:
        return cls(config.orientation_loss, config.phi_sigma_deg, config.theta_sigma_deg, uncertainty)

    @property
    def sigmas(self) -> dict[str, float]:
        return {t: float(s) for t, s in zip(TASKS, torch.exp(self.log_sigma.detach()), strict=True)}

    def task_losses(self, outputs: PedRecOutput, batch: Mapping[str, torch.Tensor]) -> dict[str, torch.Tensor]:
        """Unweighted losses of the tasks (and orientation parts) that have labels in this batch."""
        b, j = outputs.joints_2d.shape[:2]
        check_batch(batch, b, j)
        losses: dict[str, torch.Tensor | None] = {
            "joints_2d": joints_l1(outputs.joints_2d, batch["joints_2d"], batch["joints_2d_valid"]),
            "joints_3d": joints_l1(outputs.joints_3d, batch["joints_3d"], batch["joints_3d_valid"]),
            "visibility": visibility_bce(outputs.visibility_logits, batch["visibility"], batch["visibility_supported"]),
        }
        if self.orientation_loss == "bins_ce":
            theta, phi = orientation_bins_ce(outputs, batch, self.phi_sigma_deg, self.theta_sigma_deg)
        else:
            theta, phi = orientation_softargmax_l1(outputs.orientation, batch)
        parts = [p for p in (theta, phi) if p is not None]
        losses["orientation_theta"], losses["orientation_phi"] = theta, phi
        losses["orientation"] = sum(parts) / len(parts) if parts else None
        return {k: v for k, v in losses.items() if v is not None}

    def forward(
        self, outputs: PedRecOutput, batch: Mapping[str, torch.Tensor]
    ) -> tuple[torch.Tensor, dict[str, float]]:
        """-> (total loss, {task: detached float}); tasks without labels in the batch are absent from the dict."""
        losses = self.task_losses(outputs, batch)
        present = [i for i, t in enumerate(TASKS) if t in losses]
        # Start from a zero tied to the graph so backward() also works for a batch without any label.
        total = self.log_sigma.sum() * 0.0 + outputs.joints_2d.sum() * 0.0
        if self.uncertainty:
            sigma = torch.exp(self.log_sigma)
            for i in present:
                total = total + _TASK_FACTOR[TASKS[i]] * losses[TASKS[i]] / sigma[i] ** 2
            if present:
                total = total + torch.log1p(torch.prod(sigma[present]))
        else:
            for i in present:
                total = total + losses[TASKS[i]]
        logs = {k: float(v.detach()) for k, v in losses.items()}
        logs["total"] = float(total.detach())
        if self.uncertainty:
            logs.update({f"sigma_{t}": s for t, s in self.sigmas.items()})
        return total, logs
