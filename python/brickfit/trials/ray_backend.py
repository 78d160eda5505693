"""Trials as Ray tasks (``brickfit trials --backend ray``; ``ray`` is the optional extra
``.[cluster]``): on an existing Ray cluster (``address``, e.g. ``"auto"`` on a cluster node or
``"ray://head:10001"``) or, without one, on a local Ray started for the run with ``workers``
CPUs.

The same contract as the local process pool (brickfit.trials.isolation.TrialPool): at most
``workers`` trials at once, each in a fresh process (a task's worker exits after it:
``max_calls=1``, so no trial inherits another's simulator or GL state), records yielded as
trials end; a trial that raises is a "raised" record with its traceback, one whose worker dies
is "died", one still running ``time_limit_s`` seconds after it started is cancelled (its worker
killed) and is "timeout" (counted from its submission, so no more trials are in flight than
the cluster has CPUs). A trial depends only on its seed and config, so a record is the same
wherever it ran, but for its wall-clock fields (``wall_s``, ``tracker_estimates_per_s``);
except with ``delay_by_compute``, where the measured compute time decides when commands act.
The cluster's nodes need brickfit installed (the same version) and its Python packages.
"""

from __future__ import annotations

import time
import traceback
from dataclasses import dataclass
from typing import Any, Iterator, Optional

from brickfit.trials.isolation import Pool, TrialFunction, failure_record
from brickfit.trials.scenario import TrialConfig

RAY_MISSING = "--backend ray needs ray, an optional extra: pip install 'brickfit[cluster]'"


class RayConnectionError(RuntimeError):
    """Ray could not be started, or the cluster at the address not reached."""


def _ray() -> Any:
    try:
        import ray
    except ImportError as e:
        raise ImportError(RAY_MISSING) from e
    return ray


def _run(trial: TrialFunction, cfg: TrialConfig) -> tuple:
    """The task's body (in the Ray worker): the record, or what the trial raised."""
    try:
        return ("ok", trial(cfg))
    except Exception as e:  # noqa: BLE001 - everything a trial raises is its failure
        return ("raised", f"{type(e).__name__}: {e}", traceback.format_exc())


@dataclass
class _Running:
    cfg: TrialConfig
    ref: Any
    started: float


class RayPool(Pool):
    """Runs trials as Ray tasks, at most ``workers`` at once; the interface of TrialPool
    (``run(jobs)`` yields records as trials end, ``stop()`` cancels those running)."""

    def __init__(self, workers: int = 1, time_limit_s: Optional[float] = 600.0, address: Optional[str] = None) -> None:
        if workers < 1:
            raise ValueError(f"workers: expected at least 1, got {workers}")
        if time_limit_s is not None and not time_limit_s > 0:
            raise ValueError(f"time_limit_s: expected > 0 seconds or None, got {time_limit_s}")
        ray = _ray()
        self.ray, self.workers, self.time_limit_s = ray, workers, time_limit_s
        self._started_ray = not ray.is_initialized()
        if self._started_ray:
            options: dict[str, Any] = {"include_dashboard": False, "log_to_driver": False,
                                       "configure_logging": False}
            if address is None:
                options["num_cpus"] = workers  # a local Ray for this run
            try:
                ray.init(address=address, **options)
            except Exception as e:  # noqa: BLE001 - Ray raises ConnectionError, RuntimeError, ValueError...
                raise RayConnectionError(f"--ray-address {address!r}: could not start or reach Ray "
                                         f"({type(e).__name__}: {e})") from e
        # A trial's time limit runs from its submission: no more in flight than the CPUs that
        # can start them at once.
        cpus = int(ray.cluster_resources().get("CPU", workers))
        if 0 < cpus < workers:
            self.workers = cpus
        self._task = ray.remote(num_cpus=1, max_calls=1, max_retries=0)(_run)
        self._running: list[_Running] = []

    def _start(self, trial: TrialFunction, cfg: TrialConfig) -> None:
        self._running.append(_Running(cfg, self._task.remote(trial, cfg), time.monotonic()))

    def stop(self) -> None:
        """Cancels every trial still running (killing its worker)."""
        for r in self._running:
            self.ray.cancel(r.ref, force=True)
        self._running.clear()

    def close(self) -> None:
        """Stops, and shuts down the Ray this pool started (not a cluster's, nor one already
        running in this process)."""
        self.stop()
        if self._started_ray and self.ray.is_initialized():
            self.ray.shutdown()

    def _collect(self) -> Iterator[dict[str, Any]]:
        timeout = None
        if self.time_limit_s is not None:
            deadline = min(r.started for r in self._running) + self.time_limit_s
            timeout = max(0.0, deadline - time.monotonic())
        ready, _ = self.ray.wait([r.ref for r in self._running], num_returns=1, timeout=timeout)
        now = time.monotonic()
        done = set(ready)
        for r in list(self._running):
            if r.ref in done:
                self._running.remove(r)
                yield self._finish(r, now)
            elif self.time_limit_s is not None and now - r.started >= self.time_limit_s:
                self.ray.cancel(r.ref, force=True)
                self._running.remove(r)
                yield failure_record(r.cfg, "timeout", f"hung: cancelled after {self.time_limit_s:.0f} s of wall-clock "
                                     "time", wall_s=now - r.started)

    def _finish(self, r: _Running, now: float) -> dict[str, Any]:
        try:
            message = self.ray.get(r.ref)
        except self.ray.exceptions.RayError as e:  # the worker died (or the node with it)
            return failure_record(r.cfg, "died", f"the trial's Ray worker died: {type(e).__name__}: {e}",
                                  wall_s=now - r.started)
        if message[0] == "ok":
            return message[1]
        return failure_record(r.cfg, "raised", message[1], message[2], wall_s=now - r.started)
