"""Write pedrec/nn/backbones/data/blazepose_full.json: the weight-free graph of BlazePose GHUM full.

Read from pose_landmark_full.tflite in the mediapipe 0.10.14 wheel (Apache-2.0; install it with
`pip install --no-deps mediapipe==0.10.14`). The test tests/pedrec/nn/test_blazepose.py checks that the shipped
file equals what this script writes.

    python tools/make_blazepose_spec.py [--tflite PATH] [--out PATH]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from pedrec.nn.backbones import blazepose
from pedrec.nn.tflite_graph import read_graph_spec


def spec_text(tflite: Path) -> str:
    """The JSON text of the compact spec of a .tflite file."""
    return json.dumps(read_graph_spec(tflite).compact().to_dict(), separators=(",", ":"), sort_keys=True) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--tflite", type=Path, default=None, help="default: the installed mediapipe wheel's file")
    ap.add_argument("--out", type=Path, default=blazepose.SPEC_FILE)
    args = ap.parse_args(argv)
    text = spec_text(args.tflite or blazepose.weights_file())
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(text)
    print(f"wrote {args.out} ({len(text)} bytes)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
