"""The grasp-trial runner behind ``brickfit trials``: many randomised trials, in parallel,
each in its own process, one JSON line each (appended and flushed as each trial ends, so
nothing finished is lost: a crashed trial is a failed record, Ctrl-C writes the summary of
what finished, ``--resume`` continues), a summary, a table and pictures (thesis Figs. 16-17)."""

from __future__ import annotations

import json
import os
import sys
import time
from dataclasses import asdict, replace
from functools import partial
from pathlib import Path
from typing import Any, Optional

import numpy as np

from brickfit.progress import progress_line
from brickfit.trials.isolation import TrialFunction, TrialPool
from brickfit.trials.loop import run_trial
from brickfit.trials.pile import NEIGHBOUR_MOVED
from brickfit.trials.plots import draw_figures
from brickfit.trials.scenario import TrialConfig


BACKENDS = ("local", "ray")
# What a trial's record measures in wall-clock time: the only fields that may differ between
# two runs of the same seed (on another machine, backend or load).
WALL_CLOCK_FIELDS = ("wall_s", "tracker_estimates_per_s")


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
    pile = [r for r in records if r.get("scene") == "stockpile"]
    pile_summary = {} if not pile else {"stockpile": {
        # of the trials whose magnet took some brick of the pile (the last it held)
        "dropped": sum(bool((r.get("picked") or {}).get("dropped")) for r in pile),
        "picked_target_colour": sum((r.get("picked") or {}).get("colour") == r["colour"] for r in pile),
        "picked_other_colour": sum(r.get("picked") is not None and r["picked"]["colour"] != r["colour"] for r in pile),
        "picked_intended": sum(bool((r.get("picked") or {}).get("intended")) for r in pile),
        # the brick the strategy's estimate lay on when its last descent began (PileTruth.named)
        "picked_named": sum(bool((r.get("picked") or {}).get("named")) for r in pile),
        "trials_with_neighbours_moved": sum(r.get("neighbours_moved", 0) > 0 for r in pile),
        "max_neighbour_moved_m": max((r["neighbours_max_moved_m"] for r in pile if "neighbours_max_moved_m" in r),
                                     default=None),
    }}
    return {
        "n": len(records), "successes": len(ok),
        "success_rate": len(ok) / len(records) if records else 0.0,
        "median_time_to_attach_s": _median(attach), "p90_time_to_attach_s": _p90(attach),
        "median_time_to_lift_s": _median(lift), "p90_time_to_lift_s": _p90(lift),
        "median_time_base_stopped_s": _median([r["time_base_stopped_s"] for r in ok]),
        "errors": {kind: [r["seed"] for r in records if (r.get("error") or {}).get("kind") == kind]
                   for kind in ("raised", "timeout", "died")},
        "median_offset_m": _median(offsets),
        "median_tracker_estimates_per_s": _median(rates),
        "median_odometry_error_m": _median([r["odometry_error_m"] for r in records
                                            if r["odometry_error_m"] is not None]),
        "trials_with_retries": sum(r["attempts"] > 1 for r in records),
        "successes_after_retry": sum(r["attempts"] > 1 for r in ok),
        "said_done_not_lifted": [r["seed"] for r in records if r["strategy_says_done"] and not r["success"]],
        "failures": {r["seed"]: {"final_stage": r["final_stage"], "reason": r["reason"], "attempts": r["attempts"]}
                     for r in records if not r["success"]},
        **pile_summary,
    }


def filmed_trial(cfg: TrialConfig, video_path: Optional[str] = None, rerun: bool = False,
                 rerun_save: Optional[str] = None) -> dict[str, Any]:
    """One trial on film, written to ``video_path`` as it runs (brickfit.trials.film), and/or
    in a rerun view (in the trial's own process, so the frames never cross a pipe)."""
    return run_trial(cfg, video=video_path, rerun=rerun, rerun_save=rerun_save)


def read_records(path: Path) -> list[dict[str, Any]]:
    """The records of a ``trials.jsonl``; a last line cut short (the run was killed while
    writing it) is dropped from the file, and its trial runs again on ``--resume``."""
    if not path.exists():
        return []
    text = path.read_text()
    lines = text.splitlines(keepends=True)
    records = []
    for i, line in enumerate(lines):
        try:
            records.append(json.loads(line))
        except json.JSONDecodeError:
            if i != len(lines) - 1:
                raise ValueError(f"{path}: line {i + 1} is not a JSON record (only a last line may be cut short)")
            path.write_text("".join(lines[:i]))
    return records


def _append(path: Path, record: dict[str, Any]) -> None:
    with open(path, "a") as f:
        f.write(json.dumps(record) + "\n")
        f.flush()
        os.fsync(f.fileno())


def run_trials(n: int, strategy: str, seed: int = 0, out: Optional[str] = None, workers: int = 1,
               base: Optional[TrialConfig] = None, progress: bool = True, video: bool = False,
               time_limit_s: Optional[float] = 600.0, trial: TrialFunction = run_trial,
               resume: bool = False, rerun: bool = False, rerun_save: Optional[str] = None,
               backend: str = "local", ray_address: Optional[str] = None) -> dict[str, Any]:
    """Runs ``n`` trials with seeds seed .. seed + n - 1, each in its own process
    (``brickfit.trials.isolation``): a trial that raises, runs past ``time_limit_s`` seconds of
    wall-clock time or kills its process is recorded as failed with the reason, and the others
    go on. Into ``out`` when given: ``run.json`` (this call's arguments), ``trials.jsonl`` (one
    line per trial, appended and flushed as each ends), ``summary.json`` and pictures, and with
    ``video`` a video of the first trial (the wrist camera beside a third-person view);
    ``rerun`` / ``rerun_save``: the first trial in a rerun viewer / an .rrd file. Ctrl-C stops the trials still
    running and writes the summary of those that finished (``"interrupted": true``).
    ``resume`` continues the run in ``out`` (see ``resume_trials``). ``trial`` is the function
    that runs one trial (module-level, it is pickled; tests pass failing ones). ``backend``:
    "local" (a process pool on this machine, the default) or "ray" (Ray tasks,
    brickfit.trials.ray_backend, on the cluster at ``ray_address`` or a local Ray); the same
    seeds give the same records on either. Returns the summary."""
    if backend not in BACKENDS:
        raise ValueError(f"backend: expected one of {BACKENDS}, got {backend!r}")
    if n < 1:
        raise ValueError(f"n: expected at least 1 trial, got {n}")
    if workers < 1:
        raise ValueError(f"workers: expected at least 1, got {workers}")
    base = replace(base if base is not None else TrialConfig(), strategy=strategy)
    configs = [replace(base, seed=seed + i) for i in range(n)]
    out_dir = Path(out) if out else None
    records: list[dict[str, Any]] = []
    if out_dir and resume:
        records = read_records(out_dir / "trials.jsonl")
        done = {r["seed"] for r in records}
        configs = [c for c in configs if c.seed not in done]
    elif out_dir:
        out_dir.mkdir(parents=True, exist_ok=True)
        (out_dir / "trials.jsonl").write_text("")
        (out_dir / "run.json").write_text(json.dumps({
            "n": n, "strategy": strategy, "seed": seed, "video": video, "time_limit_s": time_limit_s,
            "config": {k: v for k, v in asdict(base).items() if k not in ("seed", "strategy")}}, indent=1))
    jobs: list[tuple[TrialFunction, TrialConfig]] = [(trial, c) for c in configs]
    filmed = (video and out_dir) or rerun or rerun_save
    if filmed and jobs and jobs[0][1].seed == seed and trial is run_trial:
        # absolute paths: the trial may run in another working directory (a Ray worker)
        jobs[0] = (partial(filmed_trial,
                           video_path=str((out_dir / f"trial_{seed}.avi").resolve()) if video and out_dir else None,
                           rerun=rerun, rerun_save=str(Path(rerun_save).resolve()) if rerun_save else None), jobs[0][1])
    t0 = time.perf_counter()
    interrupted = False
    if backend == "ray":
        from brickfit.trials.ray_backend import RayPool

        pool: Any = RayPool(workers, time_limit_s, ray_address)
    else:
        pool = TrialPool(workers, time_limit_s)
    try:
        for rec in pool.run(jobs):
            records.append(rec)
            if out_dir:
                _append(out_dir / "trials.jsonl", rec)
            if progress:
                _progress(records, n, time.perf_counter() - t0)
    except KeyboardInterrupt:
        interrupted = True
        pool.stop()
    finally:
        if hasattr(pool, "close"):
            pool.close()
    if progress:
        sys.stderr.write("\n")
    records.sort(key=lambda r: r["seed"])
    summary = summarise(records)
    finished = {r["seed"] for r in records}
    summary.update(strategy=strategy, first_seed=seed, last_seed=seed + n - 1, requested=n, backend=backend,
                   workers=workers,
                   wall_s=time.perf_counter() - t0, interrupted=interrupted,
                   unfinished_seeds=[s for s in range(seed, seed + n) if s not in finished],
                   config={k: v for k, v in asdict(base).items() if k != "seed"})
    if out_dir:
        (out_dir / "summary.json").write_text(json.dumps(summary, indent=1))
        draw_figures(records, out_dir, base.colour)
    print_table(records, summary)
    if interrupted:
        sys.stderr.write(f"interrupted: {len(records)} of {n} trials finished; "
                         f"continue with: brickfit trials --resume {out_dir}\n" if out_dir else "interrupted\n")
    return summary


def resume_trials(out: str, workers: int = 1, progress: bool = True, trial: TrialFunction = run_trial,
                  backend: str = "local", ray_address: Optional[str] = None) -> dict[str, Any]:
    """Continues the run whose ``run.json`` and ``trials.jsonl`` are in ``out``: the trials
    with no record yet run with the run's own settings, their records are appended, and the
    summary covers them all."""
    path = Path(out) / "run.json"
    if not path.exists():
        raise ValueError(f"resume: expected a folder written by brickfit trials (with run.json), got {out!r}")
    run = json.loads(path.read_text())
    config = dict(run["config"])
    config["distance"] = tuple(config["distance"])
    base = TrialConfig(strategy=run["strategy"], **config)
    return run_trials(run["n"], run["strategy"], run["seed"], out, workers, base, progress, run["video"],
                      run["time_limit_s"], trial, resume=True, backend=backend, ray_address=ray_address)


def _progress(records: list[dict[str, Any]], n: int, elapsed: float) -> None:
    progress_line(len(records), n, elapsed, "trials", f"{sum(r['success'] for r in records)} lifted")


def _fmt(v: Optional[float], width: int, scale: float = 1.0, digits: int = 2) -> str:
    return f"{'-':>{width}}" if v is None else f"{v * scale:{width}.{digits}f}"


def print_table(records: list[dict[str, Any]], summary: dict[str, Any]) -> None:
    print(f"{'seed':>5} {'ok':>3} {'attach s':>8} {'lift s':>6} {'tries':>5} {'stopped s':>9} {'offset cm':>9} "
          f"{'odo cm':>6} {'est/s':>6}  final stage / reason")
    for r in records:
        print(f"{r['seed']:5d} {'yes' if r['success'] else 'no':>3} {_fmt(r['time_to_attach_s'], 8)} "
              f"{_fmt(r['time_to_lift_s'], 6)} {r['attempts']:5d} {_fmt(r['time_base_stopped_s'], 9)} "
              f"{_fmt(r['final_offset_norm_m'], 9, 100, 1)} {_fmt(r['odometry_error_m'], 6, 100, 1)} "
              f"{_fmt(r['tracker_estimates_per_s'], 6, 1, 0)}  {r['final_stage']}"
              + ("" if r["success"] else f": {r['reason']}"))
    s = summary
    print(f"{s.get('strategy', '')}: {s['successes']}/{s['n']} lifted ({100 * s['success_rate']:.1f} %), "
          f"time to attach median {_fmt(s['median_time_to_attach_s'], 0)} s, time to lift median "
          f"{_fmt(s['median_time_to_lift_s'], 0)} s (p90 {_fmt(s['p90_time_to_lift_s'], 0)} s), "
          f"median offset {_fmt(s['median_offset_m'], 0, 100, 1)} cm, retried {s['trials_with_retries']}")
    if "stockpile" in s:
        p = s["stockpile"]
        print(f"stockpile: the target's colour picked in {p['picked_target_colour']}, another colour in "
              f"{p['picked_other_colour']}, dropped in {p['dropped']}, the brick it named (descended on) in "
              f"{p['picked_named']}, the rule's brick from the start (top layer, nearest) in "
              f"{p['picked_intended']}; neighbours moved > {NEIGHBOUR_MOVED * 100:.0f} cm in {p['trials_with_neighbours_moved']} (furthest {_fmt(p['max_neighbour_moved_m'], 0, 100, 1)} cm)")
    failed = [r["seed"] for r in records if not r["success"]]
    if failed:
        print(f"failed seeds {failed}; each reproduces alone, e.g. brickfit trials --n 1 --seed {failed[0]} "
              f"--strategy {s.get('strategy', 'nonstop')} (with this run's other options)")
