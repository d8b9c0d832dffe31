"""Painting speed of looks: UV texture per body at 1024 and accessories, on one core.

first_s        the first paint of the process (builds the shared UV raster of the topology once)
new_body_s     a paint on a body not seen before (per-body texel fields + painting): the per-person cost
same_body_s    repainting another look on a body already seen (fields cached)
accessories_s  accessories(look, mesh) per body
Each figure is wall time; the *_cpu_s twins are the process's CPU time over the same calls (the one-core cost,
less sensitive to other jobs on a shared machine).
Bodies are Anny rest-pose surfaces from the production provider (built from the basis); building them is not timed.

Usage: PYTHONPATH=. python bench/looks_paint.py [--bodies 4] [--size 1024]
Prints one JSON object.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(var, "1")
sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--bodies", type=int, default=4)
    ap.add_argument("--size", type=int, default=1024)
    a = ap.parse_args()
    import cv2
    import numpy as np

    cv2.setNumThreads(1)
    from simgen.humanoid.bodies.anny import AnnyBody, build_anny
    from simgen.humanoid.looks import accessories, paint_texture, sample_look

    rng = np.random.default_rng(0)
    bodies = [build_anny(AnnyBody(gender=float(rng.uniform()), age=float(rng.uniform(0.3, 1.0)),
                                  weight=float(rng.uniform(0.2, 0.8)), stature=float(rng.uniform(0.2, 0.8)))).body_mesh
              for _ in range(a.bodies + 1)]
    looks = [sample_look(s) for s in range(3 * a.bodies + 3)]
    def timed(fn, *args) -> tuple[float, float]:
        w, c = time.perf_counter(), time.process_time()
        fn(*args)
        return time.perf_counter() - w, time.process_time() - c

    first = timed(paint_texture, looks[0], bodies[0], a.size)
    new, same, acc = [], [], []
    for i, body in enumerate(bodies[1:]):
        new.append(timed(paint_texture, looks[3 * i + 1], body, a.size))
        same.append(timed(paint_texture, looks[3 * i + 2], body, a.size))
        acc.append(timed(accessories, looks[3 * i + 3], body))
    out = {"bench": "looks_paint", "size": a.size, "bodies": a.bodies}
    for name, xs in (("first", [first]), ("new_body", new), ("same_body", same), ("accessories", acc)):
        out[f"{name}_s"] = round(float(np.median([x[0] for x in xs])), 3)
        out[f"{name}_cpu_s"] = round(float(np.median([x[1] for x in xs])), 3)
    out["new_body_max_s"] = round(max(x[0] for x in new), 3)
    from pedrec.machine import environment_facts

    out.update(load_avg_1m=round(os.getloadavg()[0], 2), env=environment_facts(device="cpu (numpy/OpenCV)"))
    print(json.dumps(out))


if __name__ == "__main__":
    main()
