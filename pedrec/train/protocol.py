"""The Markdown training protocol of a run (protocol.md), rebuilt from the run's history after every epoch."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from pedrec.train.schedule import EpochPlan


def _fmt(v: Any) -> str:
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


def _table(header: Sequence[str], rows: Sequence[Sequence[Any]]) -> list[str]:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(_fmt(v) for v in r) + " |" for r in rows]
    return lines


def render_protocol(
    *,
    name: str,
    run_info: dict[str, Any],
    train_sets: Sequence[dict[str, Any]],
    val_sets: Sequence[dict[str, Any]],
    plans: Sequence[EpochPlan],
    history: Sequence[dict[str, Any]],
) -> str:
    """Markdown: run settings, datasets and sizes, the schedule (lrs per group, frozen flags), per-epoch metrics."""
    out = [f"# Training protocol: {name}", ""]
    out += _table(["setting", "value"], [[k, v] for k, v in run_info.items()]) + [""]
    out += ["## Datasets", "", "Training (weighted mixing, samples per epoch split by weight):", ""]
    out += _table(["name", "kind", "path", "samples", "weight", "subsample"],
                  [[d["name"], d["kind"], d["path"], d["samples"], d["weight"], d["subsample"]] for d in train_sets])
    out += ["", "Validation:", ""]
    out += _table(["name", "kind", "path", "samples"], [[d["name"], d["kind"], d["path"], d["samples"]]
                                                       for d in val_sets]) if val_sets else ["(none)"]
    out += ["", "## Schedule", ""]
    rows = []
    for p in plans:
        if p.phase_epoch:
            continue
        lrs = dict(p.max_lrs)
        rows.append([p.stage, p.cycle + 1, p.phase, f"{p.epoch}-{p.epoch + p.phase_epochs - 1}", p.frozen,
                     lrs["backbone_decay"], lrs["rest_decay"], ", ".join(p.tasks), ", ".join(p.datasets) or "all"])
    out += _table(["stage", "cycle", "phase", "epochs", "backbone frozen", "peak lr backbone", "peak lr rest",
                   "tasks", "datasets"], rows)
    out += ["", "Peak lr: the 1cycle maximum of each AdamW group (weight decay only on conv/linear weights).", ""]
    out += ["## Epochs", ""]
    if not history:
        out += ["(no epoch finished yet)"]
    else:
        metric_keys: list[str] = []
        for h in history:
            for k in h.get("val", {}):
                if k not in metric_keys and not k.endswith("_n"):
                    metric_keys.append(k)
        header = ["epoch", "stage", "phase", "frozen", "train loss", "seconds", *metric_keys]
        rows = [[h["epoch"], h["stage"], h["phase"], h["frozen"], h["train"].get("total"), h["seconds"],
                 *[h.get("val", {}).get(k) for k in metric_keys]] for h in history]
        out += _table(header, rows)
        out += ["", "Orientation: phi errors in the camera frame (equal to the allocentric errors); "
                "acc in [0, 1], mae in degrees; mpjpe in mm (26 joints, hip-relative); pck at 0.2 torso size.", ""]
        last = history[-1]
        out += ["## Final sigmas and losses", ""]
        out += _table(["key", "value"], [[k, v] for k, v in sorted(last["train"].items())])
    return "\n".join(out) + "\n"
