"""Ground contact: a vertical offset per frame that puts the feet on z = 0 without penetration and without popping.

offset(t) = base(t) + lift(t).
- base(t) removes the source's floor: minus a smooth floor estimate, the low percentile of the lowest body point
  over a window of +-FLOOR_WINDOW_S (a window always holds stance frames of a walk or run; flight phases stay in
  the air), box-blurred over the same radius. It may drift slowly (mocap floors are rarely level in the data).
  The blur can leave a stretch of stance frames hovering a few millimetres above the floor; a settle term lowers
  them: the height above the floor eroded by a min-filter of radius SETTLE_WINDOW_S and box-blurred within it,
  which is smooth and never more than the height it removes (so it makes nothing penetrate).
- lift(t) >= 0 removes what still penetrates (source glitches): the penetration depth dilated by a max-filter of
  radius r and then box-blurred with radius <= r, which is smooth and never below the depth it must remove (every
  blur window lies inside the dilation window of its centre).
"""

from __future__ import annotations

import numpy as np

FLOOR_PERCENTILE = 10.0
FLOOR_WINDOW_S = 0.3
LIFT_SMOOTH_S = 0.15
SETTLE_WINDOW_S = 0.25


def _radius(times: np.ndarray, seconds: float) -> int:
    dt = float(np.median(np.diff(times))) if len(times) > 1 else 1.0
    return max(0, int(round(seconds / max(dt, 1e-9))))


def _window(x: np.ndarray, r: int, fn) -> np.ndarray:
    n = len(x)
    return np.array([fn(x[max(0, i - r) : i + r + 1]) for i in range(n)])


def ground_offsets(
    lowest_z: np.ndarray,
    times: np.ndarray,
    floor_window_s: float = FLOOR_WINDOW_S,
    lift_smooth_s: float = LIFT_SMOOTH_S,
) -> tuple[np.ndarray, np.ndarray]:
    """(base, lift), each (T,), for the lowest body point ``lowest_z`` (T,) of each frame at ``times`` (T,) s;
    the vertical offset to add to each frame is base + lift."""
    lowest_z = np.asarray(lowest_z, dtype=float)
    times = np.asarray(times, dtype=float)
    if lowest_z.size == 0:
        return np.zeros(0), np.zeros(0)
    rf = _radius(times, floor_window_s)
    floor = _window(lowest_z, rf, lambda w: np.percentile(w, FLOOR_PERCENTILE))
    if rf > 0:
        floor = _window(floor, rf, np.mean)
    base = -floor
    rs = _radius(times, SETTLE_WINDOW_S)
    if rs > 0:
        height = np.maximum(0.0, lowest_z + base)
        base = base - _window(_window(height, rs, np.min), rs, np.mean)
    depth = np.maximum(0.0, -(lowest_z + base))
    if not np.any(depth > 0):
        return base, np.zeros_like(base)
    r = _radius(times, lift_smooth_s)
    lift = _window(depth, r, np.max)
    if r > 0:
        lift = np.maximum(_window(lift, r, np.mean), depth)
    return base, lift
