"""`simgen retarget CLIP --out TRAJ.npz --report REPORT.json`: IK retargeting of a mocap clip onto a humanoid."""

from __future__ import annotations

import argparse

from pedrec.atomic import atomic_write_json
from simgen.humanoid.bodies import Body, body_model, body_model_names


def add_clip_arguments(p: argparse.ArgumentParser) -> None:
    """Options shared by `retarget` and `preview` for reading and solving a clip."""
    p.add_argument("--rig", default="auto", help="rig map: auto (by joint names), a known rig name, or a YAML path")
    p.add_argument(
        "--body-seed",
        type=int,
        default=None,
        help="sample the humanoid's body with this seed (default: the model's standard adult body)",
    )
    p.add_argument(
        "--body-model",
        choices=body_model_names(),
        default="anny",
        help="body model of the humanoid (default anny; lofted is the cheap baseline)",
    )
    p.add_argument("--asf", default=None, help="ASF skeleton of an .amc clip (default: <subject>.asf beside it)")
    p.add_argument("--every", type=int, default=None, help="solve every k-th clip frame (default: ~30 fps)")
    p.add_argument("--max-frames", type=int, default=None, help="solve at most this many frames")
    p.add_argument("--seed", type=int, default=0, help="seed of a builtin:NAME procedural motion")


def body_for(seed: int | None, model: str = "anny") -> Body:
    """The body of a seed (None: the model's standard body) for a body model."""
    m = body_model(model)
    return m.default() if seed is None else m.sample_body(seed)


def solve_clip(args: argparse.Namespace) -> object:
    """Load args.clip and retarget it as the shared options say; returns the Trajectory."""
    import numpy as np

    from simgen.mocap.sources import open_clip
    from simgen.retarget import retarget_clip

    clip = open_clip(args.clip, asf=args.asf, seed=args.seed)
    every = args.every if args.every is not None else max(1, int(round(clip.fps / 30.0)))
    if every < 1:
        raise ValueError(f"--every must be >= 1, got {every}")
    frames = np.arange(0, clip.num_frames, every)
    if args.max_frames is not None:
        if args.max_frames < 1:
            raise ValueError(f"--max-frames must be >= 1, got {args.max_frames}")
        frames = frames[: args.max_frames]
    return retarget_clip(clip, body_for(args.body_seed, args.body_model), rig=args.rig, frames=frames)


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("retarget", help="retarget a mocap clip (BVH, CMU AMC, builtin:NAME) onto a humanoid")
    p.add_argument("clip", help="a .bvh or .amc file, or builtin:NAME for a procedural motion")
    add_clip_arguments(p)
    p.add_argument("--out", required=True, help="output trajectory (.npz)")
    p.add_argument("--report", required=True, help="output quality report (.json)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    traj = solve_clip(args)
    traj.save(args.out)
    atomic_write_json(args.report, traj.report, sort_keys=True)
    r = traj.report
    print(
        f"{args.clip}: rig {r['rig']}, {r['frames']} frames at {r['fps']:.1f} fps, joint error mean "
        f"{r['mean_joint_error_mm']:.1f} / max {r['max_joint_error_mm']:.1f} mm, penetration "
        f"{r['foot_penetration_mm']:.1f} mm, pelvis {r['pelvis_orientation_error_deg']:.2f} deg, head "
        f"{r['head_orientation_error_deg']:.2f} deg, {r['frames_per_second']:.0f} frames/s -> {args.out}"
    )
    return 0
