"""The grasp-trial runner behind ``brickfit trials``: many randomised trials, in parallel,
one JSON line each (written as each trial ends, so a crash loses nothing before it), a
summary, a table and pictures (thesis Figs. 16-17)."""

from __future__ import annotations

import json
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, replace
from pathlib import Path
from typing import Any, Iterable, Iterator, Optional

import numpy as np

from brickfit.trials.loop import run_trial
from brickfit.trials.plots import draw_distance, draw_offsets, write_video
from brickfit.trials.scenario import TrialConfig


def _median(values: list[float]) -> Optional[float]:
    return float(np.median(values)) if values else None


def _p90(values: list[float]) -> Optional[float]:
    return float(np.percentile(values, 90)) if values else None


def summarise(records: list[dict[str, Any]]) -> dict[str, Any]:
    ok = [r for r in records if r["success"]]
    attach = [r["time_to_attach_s"] for r in ok]
    lift = [r["time_to_lift_s"] for r in ok]
    offsets = [r["final_offset_norm_m"] for r in ok if r["final_offset_norm_m"] is not None]
    rates = [r["tracker_estimates_per_s"] for r in records if r["tracker_estimates_per_s"]]
    return {
        "n": len(records), "successes": len(ok),
        "success_rate": len(ok) / len(records) if records else 0.0,
        "median_time_to_attach_s": _median(attach), "p90_time_to_attach_s": _p90(attach),
        "median_time_to_lift_s": _median(lift), "p90_time_to_lift_s": _p90(lift),
        "median_time_base_stopped_s": _median([r["time_base_stopped_s"] for r in ok]),
        "median_offset_m": _median(offsets),
        "median_tracker_estimates_per_s": _median(rates),
        "median_odometry_error_m": _median([r["odometry_error_m"] for r in records]),
        "trials_with_retries": sum(r["attempts"] > 1 for r in records),
        "successes_after_retry": sum(r["attempts"] > 1 for r in ok),
        "said_done_not_lifted": [r["seed"] for r in records if r["strategy_says_done"] and not r["success"]],
        "failures": {r["seed"]: {"final_stage": r["final_stage"], "reason": r["reason"], "attempts": r["attempts"]}
                     for r in records if not r["success"]},
    }


def run_trials(n: int, strategy: str, seed: int = 0, out: Optional[str] = None, workers: int = 1,
               base: Optional[TrialConfig] = None, progress: bool = True, video: bool = False) -> dict[str, Any]:
    """Runs ``n`` trials with seeds seed .. seed + n - 1; writes ``trials.jsonl``,
    ``summary.json`` and pictures into ``out`` when given, and with ``video`` a video of the
    first trial from the robot's camera. Returns the summary."""
    if n < 1:
        raise ValueError(f"n: expected at least 1 trial, got {n}")
    if workers < 1:
        raise ValueError(f"workers: expected at least 1, got {workers}")
    base = replace(base if base is not None else TrialConfig(), strategy=strategy)
    configs = [replace(base, seed=seed + i) for i in range(n)]
    out_dir = Path(out) if out else None
    if out_dir:
        out_dir.mkdir(parents=True, exist_ok=True)
        (out_dir / "trials.jsonl").write_text("")
    records: list[dict[str, Any]] = []
    t0 = time.perf_counter()
    first = None
    if video and out_dir:
        first = run_trial(configs[0], record_frames=True)
        write_video(first, out_dir / f"trial_{configs[0].seed}.avi", base)
        first.pop("_frames", None)
        configs = configs[1:]
    pool = ProcessPoolExecutor(max_workers=workers) if workers > 1 else None
    try:
        results = pool.map(run_trial, configs) if pool else map(run_trial, configs)
        for rec in _chain(first, results):
            records.append(rec)
            if out_dir:
                with open(out_dir / "trials.jsonl", "a") as f:
                    f.write(json.dumps(rec) + "\n")
            if progress:
                _progress(records, n, time.perf_counter() - t0)
    finally:
        if pool:
            pool.shutdown(cancel_futures=True)
    if progress:
        sys.stderr.write("\n")
    summary = summarise(records)
    summary.update(strategy=strategy, first_seed=seed, last_seed=seed + n - 1, wall_s=time.perf_counter() - t0,
                   config={k: v for k, v in asdict(base).items() if k != "seed"})
    if out_dir:
        (out_dir / "summary.json").write_text(json.dumps(summary, indent=1))
        draw_distance(records, out_dir / "distance.png")
        draw_offsets(records, out_dir / "offsets.png", base.colour)
    print_table(records, summary)
    return summary


def _progress(records: list[dict[str, Any]], n: int, elapsed: float) -> None:
    done = len(records)
    bar = "#" * int(30 * done / n)
    ok = sum(r["success"] for r in records)
    eta = elapsed / done * (n - done)
    sys.stderr.write(f"\r[{bar:<30}] {done}/{n} trials, {ok} lifted, eta {eta:4.0f} s")
    sys.stderr.flush()


def _fmt(v: Optional[float], width: int, scale: float = 1.0, digits: int = 2) -> str:
    return f"{'-':>{width}}" if v is None else f"{v * scale:{width}.{digits}f}"


def print_table(records: list[dict[str, Any]], summary: dict[str, Any]) -> None:
    print(f"{'seed':>5} {'ok':>3} {'attach s':>8} {'lift s':>6} {'tries':>5} {'stopped s':>9} {'offset cm':>9} "
          f"{'odo cm':>6} {'est/s':>6}  final stage / reason")
    for r in records:
        print(f"{r['seed']:5d} {'yes' if r['success'] else 'no':>3} {_fmt(r['time_to_attach_s'], 8)} "
              f"{_fmt(r['time_to_lift_s'], 6)} {r['attempts']:5d} {r['time_base_stopped_s']:9.2f} "
              f"{_fmt(r['final_offset_norm_m'], 9, 100, 1)} {_fmt(r['odometry_error_m'], 6, 100, 1)} "
              f"{_fmt(r['tracker_estimates_per_s'], 6, 1, 0)}  {r['final_stage']}"
              + ("" if r["success"] else f": {r['reason']}"))
    s = summary
    print(f"{s.get('strategy', '')}: {s['successes']}/{s['n']} lifted ({100 * s['success_rate']:.1f} %), "
          f"time to attach median {_fmt(s['median_time_to_attach_s'], 0)} s, time to lift median "
          f"{_fmt(s['median_time_to_lift_s'], 0)} s (p90 {_fmt(s['p90_time_to_lift_s'], 0)} s), "
          f"median offset {_fmt(s['median_offset_m'], 0, 100, 1)} cm, retried {s['trials_with_retries']}")


def _chain(first: Optional[dict[str, Any]], rest: Iterable[dict[str, Any]]) -> Iterator[dict[str, Any]]:
    if first is not None:
        yield first
    yield from rest
