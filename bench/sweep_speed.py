"""Grasp sweeps before and after the speed-up (issue 13): the same seeds run by the code of
the branch point and by this code, side by side, and their records compared field by field
(all but the wall-clock ones); or two sweeps' folders compared; or every camera frame of a
few trials compared (their hashes). Saves bench/results/sweep_speed.json (one entry per label).

The code before runs from its own worktree and virtual environment, e.g.

    git worktree add --detach ../wt_base e2e037c
    (cd ../wt_base && python3 -m venv .venv && .venv/bin/python -m pip install -e .)

then

    .venv/bin/python bench/sweep_speed.py run --before-python ../wt_base/.venv/bin/python --n 20 --workers 2
    .venv/bin/python bench/sweep_speed.py compare BEFORE_DIR AFTER_DIR --label sweep_100
    .venv/bin/python bench/sweep_speed.py frames --before-python ../wt_base/.venv/bin/python --seeds 4000 4001

``run`` alternates the two (before, after; then after, before; ...) so that a machine busy
with something else weighs on both; the wall time of a sweep is its summary.json's ``wall_s``.
"""

from __future__ import annotations

import argparse
import ctypes
import gzip
import json
import os
import platform
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any, Optional

RESULTS = Path(__file__).resolve().parent / "results"
OUT = RESULTS / "sweep_speed.json"
from brickfit.trials.runner import WALL_CLOCK_FIELDS  # noqa: E402 - the only fields allowed to differ

# Runs inside either interpreter: every frame the trial's camera renders, hashed (colour and
# noisy depth, as the strategy gets them), and the record without its wall-clock fields.
_FRAME_HASHES = r"""
import hashlib, json, sys
import brickfit.trials.loop as loop
from brickfit.trials.scenario import TrialConfig
hashes, out, render = [], {}, loop.RgbdCamera.render
def hashed(self, *args, **kwargs):
    f = render(self, *args, **kwargs)
    hashes.append(hashlib.sha1(f.rgb.tobytes() + f.depth.tobytes()).hexdigest())
    return f
loop.RgbdCamera.render = hashed
config = json.loads(sys.argv[1])
for seed in json.loads(sys.argv[2]):
    hashes.clear()
    rec = loop.run_trial(TrialConfig(seed=seed, **config))
    for k in json.loads(sys.argv[3]):
        rec.pop(k, None)
    out[seed] = {"frames": list(hashes), "record": rec}
print(json.dumps(out))
"""


def read_records(folder: Path) -> dict[int, dict[str, Any]]:
    """A sweep's records by seed, from its trials.jsonl (or trials.jsonl.gz)."""
    plain, packed = folder / "trials.jsonl", folder / "trials.jsonl.gz"
    if plain.exists():
        text = plain.read_text()
    elif packed.exists():
        text = gzip.decompress(packed.read_bytes()).decode()
    else:
        raise FileNotFoundError(f"{folder}: no trials.jsonl or trials.jsonl.gz")
    records = [json.loads(line) for line in text.splitlines() if line.strip()]
    return {r["seed"]: r for r in records}


def differing_fields(a: dict[str, Any], b: dict[str, Any]) -> list[str]:
    """The fields (but the wall-clock ones) whose values differ, or that only one has."""
    keys = (set(a) | set(b)) - set(WALL_CLOCK_FIELDS)
    return sorted(k for k in keys if k not in a or k not in b or a[k] != b[k])


def compare_folders(before: Path, after: Path) -> dict[str, Any]:
    """Records compared seed by seed, and the two sweeps' wall times (summary.json)."""
    ra, rb = read_records(before), read_records(after)
    seeds = sorted(set(ra) & set(rb))
    differences = {str(s): d for s in seeds if (d := differing_fields(ra[s], rb[s]))}
    sa = json.loads((before / "summary.json").read_text())
    sb = json.loads((after / "summary.json").read_text())
    return {
        "trials": len(seeds), "records_compared": len(seeds), "records_identical": len(seeds) - len(differences),
        "seeds_only_in_one": sorted(set(ra) ^ set(rb)), "differences": differences,
        "excluded_fields": list(WALL_CLOCK_FIELDS),
        "wall_s_before": sa["wall_s"], "wall_s_after": sb["wall_s"], "ratio": sa["wall_s"] / sb["wall_s"],
        "successes_before": sa["successes"], "successes_after": sb["successes"],
        "before_dir": str(before), "after_dir": str(after),
    }


def _commit(python: str) -> Optional[str]:
    """The git commit (and whether its tree has changes) of the brickfit an interpreter imports."""
    try:
        src = subprocess.run([python, "-c", "import brickfit, os; print(os.path.dirname(brickfit.__file__))"],
                             capture_output=True, text=True, check=True).stdout.strip()
        head = subprocess.run(["git", "-C", src, "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                              check=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", src, "status", "--porcelain", "--", "."], capture_output=True,
                               text=True, check=True).stdout.strip()
        return head + ("+changes" if dirty else "")
    except (subprocess.CalledProcessError, OSError):
        return None


def _machine() -> dict[str, Any]:
    return {"cpus": os.cpu_count(), "platform": platform.platform(), "python": platform.python_version()}


def _children_cpu_s() -> float:
    """CPU seconds (user + system) of the descendants waited for so far."""
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def _adopt_orphans() -> None:
    """Makes this process the reaper of its orphaned descendants (Linux): the fork server
    outlives the ``brickfit trials`` process that started it, and the trials' CPU time reaches
    this process only through it."""
    try:
        ctypes.CDLL(None, use_errno=True).prctl(36, 1, 0, 0, 0)  # PR_SET_CHILD_SUBREAPER
    except (OSError, AttributeError):
        pass


def _reap(timeout_s: float = 60.0) -> None:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        try:
            pid, _ = os.waitpid(-1, os.WNOHANG)
        except ChildProcessError:
            return
        if pid == 0:
            time.sleep(0.05)


def sweep(python: str, out: Path, n: int, workers: int, seed: int, drift: float) -> dict[str, Any]:
    """One ``brickfit trials`` sweep (nonstop, 640x480) with this interpreter into ``out``:
    its wall time (summary.json), and the CPU time of all its processes (the trials' too;
    less sensitive than the wall time to what else the machine runs meanwhile)."""
    _adopt_orphans()
    _reap()
    load, cpu0 = os.getloadavg()[0], _children_cpu_s()
    cmd = [python, "-m", "brickfit", "trials", "--n", str(n), "--strategy", "nonstop", "--workers", str(workers),
           "--seed", str(seed), "--odometry-drift", str(drift), "--out", str(out)]
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    elapsed = time.perf_counter() - t0
    _reap()
    summary = json.loads((out / "summary.json").read_text())
    return {"dir": str(out), "wall_s": summary["wall_s"], "process_s": elapsed, "cpu_s": _children_cpu_s() - cpu0,
            "load_before": load, "load_after": os.getloadavg()[0]}


def run(args: argparse.Namespace) -> dict[str, Any]:
    work = Path(args.work or tempfile.mkdtemp(prefix="sweep_speed_"))
    rounds = []
    for r in range(args.rounds):
        order = ("before", "after") if r % 2 == 0 else ("after", "before")
        done = {}
        for which in order:
            python = args.before_python if which == "before" else sys.executable
            done[which] = sweep(python, work / f"{which}_{r}", args.n, args.workers, args.seed, args.odometry_drift)
            print(f"round {r}: {which}: {done[which]['wall_s']:.1f} s", flush=True)
        comparison = compare_folders(Path(done["before"]["dir"]), Path(done["after"]["dir"]))
        rounds.append({"order": list(order), "before": done["before"], "after": done["after"],
                       "records_identical": comparison["records_identical"],
                       "records_compared": comparison["records_compared"], "differences": comparison["differences"]})
    before = sum(r["before"]["wall_s"] for r in rounds)
    after = sum(r["after"]["wall_s"] for r in rounds)
    cpu_before = sum(r["before"]["cpu_s"] for r in rounds)
    cpu_after = sum(r["after"]["cpu_s"] for r in rounds)
    return {
        "trials": args.n, "workers": args.workers, "seed": args.seed, "odometry_drift": args.odometry_drift,
        "strategy": "nonstop", "resolution": "640x480", "rounds": rounds,
        "wall_s_before": before / len(rounds), "wall_s_after": after / len(rounds), "ratio": before / after,
        "cpu_s_before": cpu_before / len(rounds), "cpu_s_after": cpu_after / len(rounds),
        "cpu_ratio": cpu_before / cpu_after,
        "records_identical": sum(r["records_identical"] for r in rounds),
        "records_compared": sum(r["records_compared"] for r in rounds),
        "excluded_fields": list(WALL_CLOCK_FIELDS),
        "before": {"python": args.before_python, "commit": _commit(args.before_python)},
        "after": {"python": sys.executable, "commit": _commit(sys.executable)}, "machine": _machine(),
    }


def frames(args: argparse.Namespace) -> dict[str, Any]:
    config = json.loads(args.config)
    got = {}
    for which, python in (("before", args.before_python), ("after", sys.executable)):
        t0 = time.perf_counter()
        res = subprocess.run([python, "-c", _FRAME_HASHES, json.dumps(config), json.dumps(args.seeds),
                              json.dumps(list(WALL_CLOCK_FIELDS))], capture_output=True, text=True, check=True)
        got[which] = (json.loads(res.stdout.strip().splitlines()[-1]), time.perf_counter() - t0)
    per_seed = {}
    for s in map(str, args.seeds):
        fa, fb = got["before"][0][s]["frames"], got["after"][0][s]["frames"]
        per_seed[s] = {"frames_before": len(fa), "frames_after": len(fb),
                       "frames_identical": sum(x == y for x, y in zip(fa, fb)),
                       "record_differences": differing_fields(got["before"][0][s]["record"], got["after"][0][s]["record"])}
    return {"seeds": args.seeds, "config": config, "per_seed": per_seed,
            "frames_compared": sum(v["frames_before"] for v in per_seed.values()),
            "frames_identical": sum(v["frames_identical"] for v in per_seed.values()
                                    if v["frames_before"] == v["frames_after"]),
            "records_identical": sum(not v["record_differences"] for v in per_seed.values()),
            "process_s_before": got["before"][1], "process_s_after": got["after"][1],
            "before": {"python": args.before_python, "commit": _commit(args.before_python)},
            "after": {"python": sys.executable, "commit": _commit(sys.executable)}, "machine": _machine()}


def save(label: str, entry: dict[str, Any], path: Path = OUT) -> None:
    results = json.loads(path.read_text()) if path.exists() else {}
    results[label] = entry
    path.write_text(json.dumps(results, indent=1) + "\n")


def main(argv: Optional[list[str]] = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="sweeps with the code before and this code, alternately, compared")
    r.add_argument("--before-python", required=True, help="the interpreter whose brickfit is the code before")
    r.add_argument("--n", type=int, default=20)
    r.add_argument("--workers", type=int, default=2)
    r.add_argument("--seed", type=int, default=4000)
    r.add_argument("--odometry-drift", type=float, default=0.02)
    r.add_argument("--rounds", type=int, default=1, help="pairs of sweeps (the order alternates)")
    r.add_argument("--work", default=None, help="folder for the sweeps' outputs (default: a temporary one)")
    r.add_argument("--label", default=None, help="the entry's name in sweep_speed.json (default side_by_side_N)")
    c = sub.add_parser("compare", help="two sweeps' folders: records field by field, wall times")
    c.add_argument("before", type=Path)
    c.add_argument("after", type=Path)
    c.add_argument("--label", default=None, help="the entry's name in sweep_speed.json (default compare_N)")
    f = sub.add_parser("frames", help="every frame of a few trials, hashed, with the code before and this code")
    f.add_argument("--before-python", required=True)
    f.add_argument("--seeds", type=int, nargs="+", default=[4000, 4001])
    f.add_argument("--config", default="{}", help="TrialConfig fields as JSON, e.g. '{\"appearance\": \"painted\"}'")
    f.add_argument("--label", default=None, help="the entry's name in sweep_speed.json (default frames)")
    args = parser.parse_args(argv)
    if args.command == "run":
        entry, label = run(args), args.label or f"side_by_side_{args.n}"
    elif args.command == "compare":
        entry, label = compare_folders(args.before, args.after), args.label or "compare"
    else:
        entry, label = frames(args), args.label or "frames"
    summary = {k: entry[k] for k in ("trials", "workers", "wall_s_before", "wall_s_after", "ratio", "cpu_s_before",
                                     "cpu_s_after", "cpu_ratio", "records_identical",
                                     "records_compared", "frames_compared", "frames_identical") if k in entry}
    print(json.dumps(summary, indent=1))
    save(label, entry)
    print(f"saved {label} in {OUT}")
    if args.command == "frames":
        same = entry["records_identical"] == len(args.seeds) and entry["frames_identical"] == entry["frames_compared"]
    else:
        same = entry["records_identical"] == entry["records_compared"] and not entry.get("seeds_only_in_one")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
