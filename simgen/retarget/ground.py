"""Ground contact: a vertical offset per frame that puts the feet on z = 0 without penetration and without popping.

offset(t) = c + lift(t): the constant c puts the low percentile of the per-frame lowest point (the stance frames)
on the floor, so the source's own floor height is removed; lift(t) >= 0 removes what still penetrates. It is the
penetration depth dilated by a max-filter of radius r and then box-blurred with radius <= r, which keeps it smooth and
never below the depth it must remove (every blur window lies inside the dilation window of its centre).
"""

from __future__ import annotations

import numpy as np

STANCE_PERCENTILE = 5.0
SMOOTH_S = 0.15  # dilation / blur radius, seconds


def ground_offsets(lowest_z: np.ndarray, times: np.ndarray, smooth_s: float = SMOOTH_S) -> tuple[np.ndarray, float]:
    """Per-frame vertical offsets (T,) and the constant part c, for lowest body points ``lowest_z`` (T,) at
    ``times`` (T,) seconds."""
    lowest_z = np.asarray(lowest_z, dtype=float)
    times = np.asarray(times, dtype=float)
    if lowest_z.size == 0:
        return np.zeros(0), 0.0
    c = -float(np.percentile(lowest_z, STANCE_PERCENTILE))
    depth = np.maximum(0.0, -(lowest_z + c))
    if not np.any(depth > 0):
        return np.full_like(lowest_z, c), c
    dt = float(np.median(np.diff(times))) if len(times) > 1 else 1.0
    r = max(0, int(round(smooth_s / max(dt, 1e-9))))
    n = len(depth)
    idx = np.arange(n)
    dil = np.array([depth[max(0, i - r) : i + r + 1].max() for i in idx])
    if r > 0:
        lift = np.array([dil[max(0, i - r) : i + r + 1].mean() for i in idx])
        lift = np.maximum(lift, depth)  # the truncated windows at the ends stay safe too
    else:
        lift = dil
    return c + lift, c
