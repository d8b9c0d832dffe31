"""`simgen validate DIR`: check a PedRec dataset; non-zero exit naming the first violation."""

from __future__ import annotations

import argparse
import sys


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("validate", help="check a PedRec-format dataset directory against the format")
    p.add_argument("dataset", help="dataset directory (with manifest.json and shards/)")
    p.add_argument("--no-checksums", action="store_true", help="skip the sha256 comparison with the manifest")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from pedrec.dataset.validate import ValidationError, validate_dataset

    try:
        summary = validate_dataset(args.dataset, check_checksums=not args.no_checksums)
    except ValidationError as exc:
        print(f"simgen validate: INVALID {args.dataset}: {exc}", file=sys.stderr)
        return 1
    print(f"{args.dataset}: {summary}")
    return 0
