"""Each trial in a process of its own, so that nothing one trial does can cost the others:
a trial that raises, hangs past its wall-clock limit, or kills its process (a segfault, the
out-of-memory killer) comes back as a failed record naming what happened.

Processes come from a fork server (``multiprocessing``'s "forkserver" start method): a clean
process that imported the simulator once and forks one child per trial, so a child inherits
none of the caller's threads or GL state, and starting one costs milliseconds. The trial
function and its config are pickled to the child: pass a module-level function.
"""

from __future__ import annotations

import multiprocessing
import signal
import time
import traceback
from dataclasses import dataclass
from multiprocessing.connection import Connection, wait
from typing import Any, Callable, Iterable, Iterator, Optional

from brickfit.trials.scenario import Scenario, TrialConfig

TrialFunction = Callable[[TrialConfig], dict[str, Any]]

# The fork server imports these once; every trial's process starts with them loaded.
_PRELOAD = ["brickfit", "brickfit.trials.loop"]


def failure_record(cfg: TrialConfig, kind: str, message: str, detail: str = "",
                   wall_s: Optional[float] = None) -> dict[str, Any]:
    """The record of a trial that did not finish: ``kind`` is "raised", "timeout" or "died";
    every field a finished trial's record has that the summary reads is there (None where it
    was never measured), so a sweep's tables and pictures take it as they are."""
    return {
        "seed": cfg.seed, "seeds": Scenario.sample(cfg).seeds, "strategy": cfg.strategy, "colour": cfg.colour,
        "success": False, "final_stage": kind, "attempts": 0, "reason": message, "strategy_says_done": False,
        "time_to_attach_s": None, "time_to_first_attach_s": None, "time_to_lift_s": None, "sim_time_s": None,
        "delay_by_compute": cfg.delay_by_compute, "odometry_drift": cfg.odometry_drift, "appearance": cfg.appearance,
        "odometry_error_m": None, "odometry_heading_error_rad": None, "distance_driven_m": None,
        "time_base_stopped_s": None, "final_offset_m": None, "final_offset_norm_m": None,
        "tracker_estimates_per_s": None, "tracker_valid_share": None, "reinitialisations": None,
        "wall_s": wall_s, "firings": [], "trace": {"t": [], "distance_est_m": [], "speed_cmd_m_s": []},
        "error": {"kind": kind, "message": message, "detail": detail},
    }


def _child(conn: Connection, trial: TrialFunction, cfg: TrialConfig) -> None:
    # Ctrl-C is the caller's to handle (it stops the children and writes the summary); a child
    # that died of it would be recorded as a failed trial.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        result: tuple = ("ok", trial(cfg))
    except BaseException as e:  # noqa: BLE001 - everything a trial raises is its failure
        result = ("raised", f"{type(e).__name__}: {e}", traceback.format_exc())
    conn.send(result)
    conn.close()


def _signal_name(exitcode: Optional[int]) -> str:
    if exitcode is not None and exitcode < 0:
        try:
            return f"killed by {signal.Signals(-exitcode).name}"
        except ValueError:
            return f"killed by signal {-exitcode}"
    return f"exited with code {exitcode} before sending its record"


@dataclass
class _Running:
    cfg: TrialConfig
    process: Any
    conn: Connection
    started: float


class Pool:
    """What every pool of trials does: at most ``workers`` trials at once, their records
    yielded as they end. A subclass starts a trial (``_start``), collects the ended ones
    (``_collect``, a generator) and stops those running (``stop``)."""

    workers: int
    _running: list

    def run(self, jobs: Iterable[tuple[TrialFunction, TrialConfig]]) -> Iterator[dict[str, Any]]:
        pending = list(jobs)
        try:
            while pending or self._running:
                while pending and len(self._running) < self.workers:
                    self._start(*pending.pop(0))
                yield from self._collect()
        finally:
            self.stop()

    def _start(self, trial: TrialFunction, cfg: TrialConfig) -> None:
        raise NotImplementedError

    def _collect(self) -> Iterator[dict[str, Any]]:
        raise NotImplementedError

    def stop(self) -> None:
        raise NotImplementedError


class TrialPool(Pool):
    """Runs trials, at most ``workers`` at once, each in its own process, and yields their
    records as they end (completion order). A job is a ``(function, config)`` pair: the
    function runs the trial and returns its record. A trial still running ``time_limit_s``
    seconds of wall-clock time after it started is killed and recorded as "timeout"."""

    def __init__(self, workers: int = 1, time_limit_s: Optional[float] = 600.0) -> None:
        if workers < 1:
            raise ValueError(f"workers: expected at least 1, got {workers}")
        if time_limit_s is not None and not time_limit_s > 0:
            raise ValueError(f"time_limit_s: expected > 0 seconds or None, got {time_limit_s}")
        self.workers, self.time_limit_s = workers, time_limit_s
        self._context = multiprocessing.get_context("forkserver")
        self._context.set_forkserver_preload(_PRELOAD)
        self._running: list[_Running] = []

    def stop(self) -> None:
        """Kills every trial still running (Ctrl-C, or the caller stopped iterating)."""
        for r in self._running:
            r.process.kill()
            r.process.join(timeout=10)  # bounded: a process caught starting must not hang the stop
            r.conn.close()
        self._running.clear()

    def _start(self, trial: TrialFunction, cfg: TrialConfig) -> None:
        parent, child = self._context.Pipe(duplex=False)
        process = self._context.Process(target=_child, args=(child, trial, cfg), daemon=True)
        process.start()
        child.close()
        self._running.append(_Running(cfg, process, parent, time.monotonic()))

    def _collect(self) -> Iterator[dict[str, Any]]:
        timeout = None
        if self.time_limit_s is not None:
            deadline = min(r.started for r in self._running) + self.time_limit_s
            timeout = max(0.0, deadline - time.monotonic())
        # Wait on the pipes, not on the processes: a child blocks in send() until its (large)
        # record is read, and a pipe also wakes up at EOF when its child dies.
        ready = wait([r.conn for r in self._running], timeout=timeout)
        now = time.monotonic()
        for r in list(self._running):
            if r.conn in ready:
                yield self._finish(r, now)
            elif self.time_limit_s is not None and now - r.started >= self.time_limit_s:
                r.process.kill()
                yield self._retire(r, failure_record(
                    r.cfg, "timeout", f"hung: killed after {self.time_limit_s:.0f} s of wall-clock time",
                    wall_s=now - r.started))

    def _finish(self, r: _Running, now: float) -> dict[str, Any]:
        try:
            message = r.conn.recv()
        except (EOFError, OSError):
            r.process.join()
            return self._retire(r, failure_record(r.cfg, "died", f"the trial's process {_signal_name(r.process.exitcode)}",
                                                  wall_s=now - r.started))
        if message[0] == "ok":
            return self._retire(r, message[1])
        return self._retire(r, failure_record(r.cfg, "raised", message[1], message[2], wall_s=now - r.started))

    def _retire(self, r: _Running, record: dict[str, Any]) -> dict[str, Any]:
        r.process.join(timeout=30)
        if r.process.is_alive():
            r.process.kill()
            r.process.join()
        r.conn.close()
        self._running.remove(r)
        return record
