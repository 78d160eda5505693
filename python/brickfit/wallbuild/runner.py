"""Seeded wall builds, in parallel, with their files (``brickfit wall``; docs/wall.md):
``builds.jsonl`` (one record a build, written as each ends), ``summary.json`` and
``top_view.png`` (every build's laid bricks against the pattern's slots, in the wall frame).
"""

from __future__ import annotations

import json
import multiprocessing
import sys
import time
from dataclasses import replace
from pathlib import Path
from typing import Any, Optional

import numpy as np

from brickfit.wallbuild.loop import BuildConfig, run_build


def _one(job: tuple[BuildConfig, Optional[str], Optional[str]]) -> dict[str, Any]:
    cfg, video, rerun_save = job
    try:
        return run_build(cfg, video=video, rerun_save=rerun_save)
    except Exception as e:  # a build that raised is a failed build, recorded with its error
        return {"seed": cfg.seed, "complete": False, "error": f"{type(e).__name__}: {e}", "bricks": [],
                "bricks_requested": cfg.wall_pattern().bricks_requested,
                "bricks_placed": 0, "failures": [{"stage": "error", "reason": str(e)}]}


def summarise(records: list[dict[str, Any]]) -> dict[str, Any]:
    """The sweep's figures (simulation time): the share of complete builds, the placement
    errors of the placed bricks (ground plane, yaw) and of every released one, the time per
    placed brick (since the release before it)."""
    placed = [b for r in records for b in r.get("bricks", []) if b.get("placed")]
    released = [b for r in records for b in r.get("bricks", []) if "position_error_m" in b]
    pos = [b["position_error_m"] for b in placed]
    yaw = [b["yaw_error_rad"] for b in placed]
    times = [b["time_s"] for b in placed]
    med = (lambda v: float(np.median(v)) if v else None)
    return {
        "builds": len(records),
        "builds_complete": sum(bool(r.get("complete")) for r in records),
        "success_rate": (sum(bool(r.get("complete")) for r in records) / len(records)) if records else 0.0,
        "bricks_requested": sum(int(r.get("bricks_requested", 0)) for r in records),
        "bricks_placed": len(placed),
        "bricks_within_tolerance": sum(bool(b.get("within_tolerance")) for r in records for b in r.get("bricks", [])),
        "median_placement_error_m": med(pos), "max_placement_error_m": max(pos) if pos else None,
        "median_yaw_error_rad": med(yaw), "max_yaw_error_rad": max(yaw) if yaw else None,
        "median_time_per_brick_s": med(times),
        # every brick let go at its slot, placed or not (off it by more than ON_SLOT, tipped, ...)
        "bricks_released": len(released),
        "median_released_error_m": med([b["position_error_m"] for b in released]),
        "max_released_error_m": max((b["position_error_m"] for b in released), default=None),
        "failures": [{"seed": r["seed"], **f} for r in records for f in r.get("failures", [])],
    }


def top_view(records: list[dict[str, Any]], path: Path) -> Optional[Path]:
    """Each build's bricks where they came to rest (wall frame) over the pattern's slots; None
    without matplotlib."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        from matplotlib.patches import Polygon
    except ImportError:
        return None
    from brickfit import _core
    from brickfit.sim.wall import SEGMENT_LENGTH, SEGMENT_WIDTH, WallPattern, slots
    from brickfit.wallbuild.arena import SLOT_GAP

    fig, ax = plt.subplots(figsize=(10, 2.6))
    ax.add_patch(Polygon([[0, 0], [SEGMENT_LENGTH, 0], [SEGMENT_LENGTH, SEGMENT_WIDTH], [0, SEGMENT_WIDTH]],
                         closed=True, color=(0.45, 0.2, 0.6, 0.25), lw=0))
    colours = {"red": "tab:red", "green": "tab:green", "blue": "tab:blue", "orange": "tab:orange"}
    for r in records:
        if "pattern" not in r:
            continue
        pattern = WallPattern(tuple(tuple(x) for x in r["pattern"]["layers"]), tuple(r["pattern"]["orange"]))
        for slot, b in zip(slots(pattern, SLOT_GAP), r["bricks"]):
            brick = _core.Brick.mbzirc(slot.colour)
            x, y = slot.T_base_brick[0, 3], slot.T_base_brick[1, 3]
            ax.add_patch(Polygon(_box(x, y, 0.0, brick.length, brick.width), closed=True, fill=False, ls="--",
                                 ec="k", lw=0.8))
            if "rest_wall_xy" in b:
                bx, by = b["rest_wall_xy"]
                ax.add_patch(Polygon(_box(bx, by, b["rest_wall_yaw"], brick.length, brick.width), closed=True,
                                     alpha=0.35, color=colours[slot.colour]))
    ax.set_xlim(-0.1, SEGMENT_LENGTH + 0.1)
    ax.set_ylim(-0.15, SEGMENT_WIDTH + 0.15)
    ax.set_aspect("equal")
    ax.set_xlabel("x along the rgb segment (m, wall frame)")
    ax.set_title(f"{len(records)} build(s): laid bricks (filled) against the pattern's slots (dashed)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _box(x: float, y: float, yaw: float, length: float, width: float) -> list[list[float]]:
    c, s = np.cos(yaw), np.sin(yaw)
    return [[x + c * u - s * v, y + s * u + c * v] for u, v in ((-length / 2, -width / 2), (length / 2, -width / 2),
                                                                (length / 2, width / 2), (-length / 2, width / 2))]


def run_builds(n: int, seed: int = 0, out: Optional[str] = None, workers: int = 1,
               base: Optional[BuildConfig] = None, progress: bool = True, video: bool = False,
               rerun_save: Optional[str] = None) -> dict[str, Any]:
    """``n`` builds of seeds ``seed``, ``seed + 1``, ... on ``workers`` processes; ``video``:
    the first build on film too (``DIR/build_<seed>.avi``, brickfit.wallbuild.film);
    ``rerun_save``: the first build as a rerun recording (brickfit.wallbuild.view)."""
    if not isinstance(n, int) or n < 1:
        raise ValueError(f"n: expected a whole number of builds >= 1, got {n!r}")
    if not isinstance(workers, int) or workers < 1:
        raise ValueError(f"workers: expected a whole number >= 1, got {workers!r}")
    base = base if base is not None else BuildConfig()
    cfgs = [replace(base, seed=seed + k) for k in range(n)]
    folder = Path(out) if out is not None else None
    if folder is not None:
        folder.mkdir(parents=True, exist_ok=True)
        (folder / "builds.jsonl").write_text("")
    records: list[dict[str, Any]] = []
    t0 = time.perf_counter()
    ctx = multiprocessing.get_context("spawn")
    with ctx.Pool(min(workers, n)) as pool:
        jobs = [(c, str(folder / f"build_{c.seed}.avi") if video and folder is not None and k == 0 else None,
                 str(Path(rerun_save).resolve()) if rerun_save and k == 0 else None)
                for k, c in enumerate(cfgs)]
        for r in pool.imap_unordered(_one, jobs):
            records.append(r)
            if folder is not None:
                with open(folder / "builds.jsonl", "a") as f:
                    f.write(json.dumps(r) + "\n")
            if progress:
                sys.stderr.write(f"[{len(records)}/{n}] seed {r['seed']}: {r.get('bricks_placed', 0)}/"
                                 f"{r.get('bricks_requested', 0)} placed, {'complete' if r.get('complete') else 'incomplete'}"
                                 f" ({time.perf_counter() - t0:.0f} s)\n")
    records.sort(key=lambda r: r["seed"])
    summary = {**summarise(records), "seeds": [c.seed for c in cfgs], "layers": base.layers,
               "odometry_drift": base.odometry_drift, "sight": base.sight, "resolution": f"{base.width}x{base.height}",
               "wall_clock_s": time.perf_counter() - t0, "workers": workers}
    if folder is not None:
        (folder / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
        top_view(records, folder / "top_view.png")
    return summary
