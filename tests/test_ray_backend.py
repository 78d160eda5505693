"""Trials as Ray tasks (brickfit trials --backend ray) on a local Ray with 2 CPUs: the same
seeds give the same records as the local process pool (less the wall-clock fields); a trial
that raises or runs past its limit is a failed record, the others go on."""

from __future__ import annotations

import json
import os
from dataclasses import replace
from pathlib import Path

import pytest

ray = pytest.importorskip("ray")

from brickfit.trials import TrialConfig, run_trials  # noqa: E402
from brickfit.trials.ray_backend import RayPool  # noqa: E402
from brickfit.trials.runner import WALL_CLOCK_FIELDS  # noqa: E402

SMALL = TrialConfig(width=320, height=240, timeout=12.0)


TESTS = Path(__file__).resolve().parent


@pytest.fixture(scope="module")
def local_ray():
    """One local Ray for the module (2 CPUs, as this machine); the pools reuse it. Its workers
    find the tests' stand-in trials (failing_trials) on their path."""
    path = os.pathsep.join(p for p in (str(TESTS), os.environ.get("PYTHONPATH", "")) if p)
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False, configure_logging=False,
             runtime_env={"env_vars": {"PYTHONPATH": path}})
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


def test_a_trial_that_raises_hangs_or_crashes_is_a_failed_record_on_ray(local_ray):
    """failing_trials.faulty_trial: seed 0 returns, 1 raises, 2 hangs, 3 segfaults its worker;
    each is its own record and the others go on."""
    import failing_trials

    pool = RayPool(workers=2, time_limit_s=20.0)
    records = {r["seed"]: r for r in pool.run([(failing_trials.faulty_trial, replace(SMALL, seed=s))
                                               for s in range(4)])}
    pool.close()
    assert sorted(records) == [0, 1, 2, 3]
    assert records[0]["success"]
    assert records[1]["final_stage"] == "raised" and "raises on purpose" in records[1]["reason"]
    assert records[1]["error"]["detail"].startswith("Traceback")
    assert records[2]["final_stage"] == "timeout" and "cancelled after 20 s" in records[2]["reason"]
    assert records[3]["final_stage"] == "died" and "Ray worker died" in records[3]["reason"]
    assert ray.is_initialized()  # the module's Ray, not the pool's: left running
