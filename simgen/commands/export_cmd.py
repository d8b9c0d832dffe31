"""`simgen export coco|usd DIR`: a PedRec dataset as COCO keypoints JSON, or one episode as a USD stage."""

from __future__ import annotations

import argparse


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("export", help="export a PedRec dataset: COCO keypoints JSON or an episode as USD")
    kinds = p.add_subparsers(dest="export_kind", metavar="FORMAT", required=True)

    c = kinds.add_parser(
        "coco",
        help="COCO keypoints JSON (pycocotools-loadable) with PedRec labels as extra fields, plus images",
    )
    c.add_argument("dataset", help="dataset directory (with manifest.json and shards/)")
    c.add_argument("--out", default=None, help="output JSON (default DATASET/coco/person_keypoints.json)")
    c.add_argument("--images-dir", default=None, help="where the frames' images go (default DATASET/coco/images)")
    c.add_argument("--no-images", action="store_true", help="write the JSON only, no image files")
    c.set_defaults(func=run_coco)

    u = kinds.add_parser("usd", help="one scene (episode) as USD: UsdSkel skeleton animation per track and camera")
    u.add_argument("dataset", help="dataset directory (with manifest.json and shards/)")
    u.add_argument("--scene", type=int, required=True, help="scene id (frames/scene_id)")
    u.add_argument("--out", required=True, help="output stage (.usda text or .usd/.usdc binary)")
    u.set_defaults(func=run_usd)


def run_coco(args: argparse.Namespace) -> int:
    from simgen.export.coco import export_coco

    r = export_coco(args.dataset, args.out, args.images_dir, write_images=not args.no_images)
    where = f", {r.images_written} image files in {r.images_dir}" if r.images_dir is not None else ""
    print(f"wrote {r.json_path}: {r.images} images, {r.annotations} annotations{where}")
    return 0


def run_usd(args: argparse.Namespace) -> int:
    from simgen.export.usd import export_usd

    if not str(args.out).endswith((".usda", ".usd", ".usdc")):
        raise ValueError(f"--out must end in .usda, .usd or .usdc, got {args.out}")
    r = export_usd(args.dataset, args.scene, args.out)
    print(
        f"wrote {r.path}: scene {r.scene_id}, {r.frames} frames (time codes {r.time_codes[0]}..{r.time_codes[1]} "
        f"at {r.fps:g} fps), tracks {', '.join(map(str, r.tracks)) or 'none'}"
    )
    return 0
