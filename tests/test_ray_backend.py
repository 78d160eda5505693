"""Trials as Ray tasks (brickfit trials --backend ray) on a local Ray with 2 CPUs: the same
seeds give the same records as the local process pool (less the wall-clock fields); a trial
that raises or runs past its limit is a failed record, the others go on."""

from __future__ import annotations

import json
from dataclasses import replace
from functools import partial

import pytest

ray = pytest.importorskip("ray")

from brickfit.trials import TrialConfig, run_trials  # noqa: E402
from brickfit.trials.loop import run_trial  # noqa: E402
from brickfit.trials.ray_backend import RayPool  # noqa: E402
from brickfit.trials.runner import WALL_CLOCK_FIELDS  # noqa: E402

SMALL = TrialConfig(width=320, height=240, timeout=12.0)


@pytest.fixture(scope="module")
def local_ray():
    """One local Ray for the module (2 CPUs, as this machine); the pools reuse it."""
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False, configure_logging=False)
    yield
    ray.shutdown()


def _comparable(path):
    records = [json.loads(line) for line in path.read_text().splitlines()]
    return {r["seed"]: {k: v for k, v in r.items() if k not in WALL_CLOCK_FIELDS} for r in records}


def test_ray_and_the_local_pool_give_the_same_records(local_ray, tmp_path):
    kw = dict(n=3, strategy="nonstop", seed=20, workers=2, base=SMALL, progress=False)
    on_ray = run_trials(out=str(tmp_path / "ray"), backend="ray", **kw)
    local = run_trials(out=str(tmp_path / "local"), **kw)
    assert on_ray["backend"] == "ray" and local["backend"] == "local"
    a, b = _comparable(tmp_path / "ray" / "trials.jsonl"), _comparable(tmp_path / "local" / "trials.jsonl")
    assert sorted(a) == [20, 21, 22] and a == b
    assert on_ray["successes"] == local["successes"] >= 2


def test_a_failing_or_hung_trial_is_a_failed_record_on_ray(local_ray):
    pool = RayPool(workers=2, time_limit_s=120.0)
    broken = partial(run_trial, strategy_config="not a StrategyConfig")  # raises inside the task
    records = {r["seed"]: r for r in pool.run([(broken, replace(SMALL, seed=1)), (run_trial, replace(SMALL, seed=2))])}
    assert records[1]["final_stage"] == "raised" and "Error" in records[1]["reason"]
    assert records[1]["error"]["detail"].startswith("Traceback")
    assert records[2]["success"]
    pool.time_limit_s = 1.0  # a trial takes several seconds of wall clock: cancelled
    (hung,) = list(pool.run([(run_trial, replace(SMALL, seed=3))]))
    assert hung["final_stage"] == "timeout" and "cancelled after 1 s" in hung["reason"]
    pool.close()
    assert ray.is_initialized()  # the module's Ray, not the pool's: left running
