"""The progress line long runs write to stderr (grasp sweeps, recordings)."""

from __future__ import annotations

import sys

WIDTH = 30  # characters of the bar


def progress_line(done: int, total: int, elapsed_s: float, unit: str, detail: str) -> None:
    """Rewrites the terminal's line: ``[####    ] done/total unit, detail, eta S s`` (the time
    left at the rate so far)."""
    share = min(1.0, done / max(total, 1))
    eta = elapsed_s / share * (1.0 - share) if share > 0 else 0.0
    sys.stderr.write(f"\r[{'#' * int(WIDTH * share):<{WIDTH}}] {done}/{total} {unit}, {detail}, eta {eta:4.0f} s")
    sys.stderr.flush()
