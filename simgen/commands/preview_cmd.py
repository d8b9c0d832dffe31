"""`simgen preview CLIP|TRAJ --out sheet.png`: a contact sheet of rendered frames of a retargeted motion."""

from __future__ import annotations

import argparse

from simgen.commands.retarget_cmd import add_clip_arguments, body_for, solve_clip


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("preview", help="render a contact sheet (PNG) of a clip or a retargeted TRAJ.npz")
    p.add_argument("clip", help="a TRAJ.npz from `simgen retarget`, a .bvh/.amc clip or builtin:NAME")
    add_clip_arguments(p)
    p.add_argument("--out", required=True, help="output PNG")
    p.add_argument("--frames", type=int, default=12, help="number of frames on the sheet (default 12)")
    p.add_argument("--cols", type=int, default=4, help="frames per row (default 4)")
    p.add_argument(
        "--camera",
        choices=("track", "fixed"),
        default="track",
        help="track: follow the pelvis; fixed: one view of the whole path (default track)",
    )
    p.add_argument("--appearance-seed", type=int, default=0, help="seed of the humanoid's clothes and colours")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from simgen.render.backend import configure_backend

    if args.frames < 1 or args.cols < 1:
        raise ValueError("--frames and --cols must be >= 1")
    configure_backend()
    from pedrec.draw import write_image
    from simgen.retarget.preview import render_sheet
    from simgen.retarget.trajectory import Trajectory

    if str(args.clip).endswith(".npz"):
        traj = Trajectory.load(args.clip)
        body = traj.body_params() if traj.body else body_for(args.body_seed, args.body_model)
    else:
        traj = solve_clip(args)
        body = traj.body_params()
    sheet = render_sheet(
        traj, body, n_frames=args.frames, cols=args.cols, appearance_seed=args.appearance_seed, camera=args.camera
    )
    write_image(args.out, sheet)
    print(f"{args.clip}: {min(args.frames, len(traj))} frames -> {args.out} ({sheet.shape[1]}x{sheet.shape[0]})")
    return 0
