"""Training speed and the time left for the whole run, reported within the first minute of training, so that a
configuration too slow for the machine shows at once instead of after the first epoch."""

from __future__ import annotations

import time
from collections.abc import Callable


def format_duration(seconds: float) -> str:
    """`1:02:03`, or `3d 1:02:03` beyond a day."""
    s = int(round(max(0.0, seconds)))
    days, s = divmod(s, 86400)
    text = f"{s // 3600}:{s % 3600 // 60:02d}:{s % 60:02d}"
    return f"{days}d {text}" if days else text


class RunClock:
    """Counts training steps; :meth:`step` returns the speed/ETA line once, as soon as it is measured.

    The first step (loader start, cache fill, kernel set-up) is left out of the rate unless it alone took longer than
    `slow_first_s`. The line comes after `report_after_s` seconds of steps or `report_after_steps` steps, whichever
    is first; :meth:`pending` gives it at the end of an epoch that was shorter than that.
    """

    def __init__(self, steps_left: int, samples_per_step: int, report_after_s: float = 10.0,
                 report_after_steps: int = 20, slow_first_s: float = 20.0,
                 clock: Callable[[], float] = time.perf_counter) -> None:
        self.steps_left, self.samples_per_step = int(steps_left), int(samples_per_step)
        self.report_after_s, self.report_after_steps = report_after_s, report_after_steps
        self.slow_first_s = slow_first_s
        self.clock = clock
        self.t_start = clock()
        self.t_first: float | None = None
        self.steps = 0
        self.reported = False

    def step(self) -> str | None:
        now = self.clock()
        self.steps += 1
        if self.reported:
            return None
        if self.steps == 1:
            self.t_first = now
            return self._report(1, now - self.t_start) if now - self.t_start >= self.slow_first_s else None
        n, elapsed = self.steps - 1, now - self.t_first
        if elapsed >= self.report_after_s or n >= self.report_after_steps:
            return self._report(n, elapsed)
        return None

    def pending(self) -> str | None:
        """The line, if :meth:`step` has not given it yet (call at the end of an epoch)."""
        if self.reported or self.steps == 0:
            return None
        if self.steps == 1:
            return self._report(1, self.t_first - self.t_start)
        return self._report(self.steps - 1, self.clock() - self.t_first)

    def _report(self, n: int, seconds: float) -> str:
        self.reported = True
        per_step = max(seconds, 1e-6) / n
        left = max(0, self.steps_left - self.steps)
        return (f"speed: {self.samples_per_step / per_step:.1f} samples/s ({per_step:.2f} s/step over {n} "
                f"step{'s' if n != 1 else ''}); ETA for the whole run: {format_duration(left * per_step)} "
                f"({left} of {self.steps_left} steps left, validation not included)")
