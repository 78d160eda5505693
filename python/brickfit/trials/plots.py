"""The figures of a batch of trials, drawn with matplotlib (the ``.[plots]`` extra): the approach
over time (thesis Fig. 16) and the magnet's final position on the plate (Fig. 17)."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any, Optional

import numpy as np

import brickfit
from brickfit.sim.scene import PLATE_SHARE
from brickfit.strategy import StrategyConfig
from brickfit.strategy.controller import planned_distance


PLOTS_MISSING = ("the trial figures (distance.png, offsets.png) need matplotlib, an optional extra: "
                 "pip install 'brickfit[plots]'")


def pyplot() -> Any:
    """matplotlib's pyplot on the headless Agg backend, or None when matplotlib is missing."""
    try:
        import matplotlib
    except ImportError:
        return None
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def draw_figures(records: list[dict[str, Any]], out_dir: Path, colour: str = "red",
                 config: Optional[StrategyConfig] = None) -> list[Path]:
    """``distance.png`` (Fig. 16) and ``offsets.png`` (Fig. 17) in ``out_dir``; none, and a
    message on stderr, without matplotlib. Returns the paths written."""
    plt = pyplot()
    if plt is None:
        sys.stderr.write(f"note: {PLOTS_MISSING}\n")
        return []
    return [draw_distance(records, out_dir / "distance.png", config, plt),
            draw_offsets(records, out_dir / "offsets.png", colour, plt)]


def draw_distance(records: list[dict[str, Any]], path: Path, config: Optional[StrategyConfig] = None,
                  plt: Any = None) -> Path:
    """Fig. 16 of the thesis: the estimated distance from the base to the brick over time, one
    line per trial (failed ones in red), against the strategy's planned profile from the
    median start (the expected outcome)."""
    plt = plt or pyplot()
    if plt is None:
        raise ImportError(PLOTS_MISSING)
    fig, ax = plt.subplots(figsize=(7.0, 4.2))
    traced = [r for r in records if len(r["trace"]["t"]) >= 2]
    labelled: set[str] = set()
    for r in traced:
        kind = "trials" if r["success"] else "failed trials"
        ax.plot(r["trace"]["t"], r["trace"]["distance_est_m"], color="tab:blue" if r["success"] else "tab:red",
                lw=0.8, alpha=0.7, label=None if kind in labelled else kind)
        labelled.add(kind)
    if traced:
        start = float(np.median([r["trace"]["distance_est_m"][0] for r in traced]))
        t_max = max(r["trace"]["t"][-1] for r in traced)
        t, d = planned_distance(start, config or StrategyConfig(), t_max)
        ax.plot(t, d, "k--", lw=1.8, label=f"planned (from the median start, {start:.2f} m)")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("distance base to brick, estimated (m)")
    ax.set_title(f"Approach over time, {len(records)} trials (thesis Fig. 16)")
    ax.grid(True, alpha=0.3)
    ax.set_xlim(left=0.0)
    ax.set_ylim(bottom=0.0)
    if traced:
        ax.legend(loc="upper right")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def draw_offsets(records: list[dict[str, Any]], path: Path, colour: str = "red", plt: Any = None) -> Path:
    """Fig. 17 of the thesis: where the magnet was at the grip, relative to the brick's centre,
    seen from above in the brick frame (x along the brick), with the brick's top face and the
    plate (``PLATE_SHARE`` of it) to scale; centimetres."""
    plt = plt or pyplot()
    if plt is None:
        raise ImportError(PLOTS_MISSING)
    brick = brickfit.Brick.mbzirc(colour)
    fig, ax = plt.subplots(figsize=(6.4, 5.0))
    for share, style, label in ((1.0, "-", f"{colour} brick's top, {100 * brick.length:.0f} x {100 * brick.width:.0f} cm"),
                                (PLATE_SHARE, ":", "the steel plate")):
        hx, hy = 100 * share * brick.length / 2, 100 * share * brick.width / 2
        ax.plot([-hx, hx, hx, -hx, -hx], [-hy, -hy, hy, hy, -hy], style, color="0.35", lw=1.5, label=label)
    xy = np.array([r["final_offset_m"][:2] for r in records if r["final_offset_m"] is not None]).reshape(-1, 2) * 100
    ax.plot(xy[:, 0], xy[:, 1], "+", color="tab:blue", ms=8, mew=1.2,
            label=f"magnet at the grip ({len(xy)} of {len(records)} trials)")
    ax.plot([0], [0], "+", color="tab:red", ms=18, mew=2.5, label="brick's centre", zorder=5)
    ax.set_aspect("equal")
    ax.set_xlabel("x along the brick (cm)")
    ax.set_ylabel("y across the brick (cm)")
    ax.set_title("Final end-effector position on the brick (thesis Fig. 17)")
    ax.grid(True, alpha=0.3)
    ax.set_xlim(-100 * brick.length / 2 * 1.15, 100 * brick.length / 2 * 1.15)
    ax.set_ylim(-100 * brick.width / 2 * 1.5, 100 * brick.width / 2 * 1.5)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=2, fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
