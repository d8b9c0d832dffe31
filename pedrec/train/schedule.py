"""The staged curriculum flattened into epochs: stage -> cycles -> (frozen phase, unfrozen phase)."""

from __future__ import annotations

from dataclasses import dataclass

from pedrec.train.config import StageConfig


@dataclass(frozen=True)
class EpochPlan:
    """What one global epoch trains."""

    epoch: int  # global, from 0
    stage_index: int
    stage: str
    cycle: int  # from 0
    phase: str  # "frozen" | "unfrozen"
    phase_epoch: int  # epoch within the phase, from 0
    phase_epochs: int
    tasks: tuple[str, ...]
    datasets: tuple[str, ...]
    max_lrs: tuple[tuple[str, float], ...]  # group name -> peak lr

    @property
    def frozen(self) -> bool:
        return self.phase == "frozen"

    @property
    def phase_key(self) -> tuple[int, int, str]:
        return self.stage_index, self.cycle, self.phase


def phase_lrs(stage: StageConfig, phase: str) -> dict[str, float]:
    """Peak lr per optimizer group in a phase (the backbone gets 0 while frozen)."""
    if phase == "frozen":
        bb, rest = 0.0, stage.lr
    else:
        bb, rest = stage.backbone_lr, stage.unfrozen_lr
    return {"backbone_decay": bb, "backbone_no_decay": bb, "rest_decay": rest, "rest_no_decay": rest}


def epoch_plans(stages: list[StageConfig]) -> list[EpochPlan]:
    plans: list[EpochPlan] = []
    for si, st in enumerate(stages):
        for cycle in range(st.cycles):
            for phase, n in (("frozen", st.frozen_epochs), ("unfrozen", st.unfrozen_epochs)):
                lrs = tuple(phase_lrs(st, phase).items())
                for e in range(n):
                    plans.append(EpochPlan(len(plans), si, st.name, cycle, phase, e, n, tuple(st.tasks),
                                           tuple(st.datasets), lrs))
    return plans
