"""Stand-in trial functions for the runner's tests (module-level: the runner pickles them into
each trial's process). Seeds ending in 1 raise, in 2 hang, in 3 segfault; the others return a
record of the shape a real trial's has, at once."""

from __future__ import annotations

import ctypes
import os
import time
import uuid
from typing import Any

from brickfit.trials import TrialConfig, failure_record


def quick_record(cfg: TrialConfig) -> dict[str, Any]:
    rec = failure_record(cfg, "raised", "")
    rec.update(success=True, error=None, final_stage="done", reason="", attempts=1, time_to_attach_s=1.0,
               time_to_lift_s=2.0, time_base_stopped_s=0.5, odometry_error_m=0.01, token=uuid.uuid4().hex)
    return rec


def faulty_trial(cfg: TrialConfig) -> dict[str, Any]:
    if cfg.seed % 10 == 1:
        raise ValueError(f"seed {cfg.seed} raises on purpose")
    if cfg.seed % 10 == 2:
        time.sleep(3600)
    if cfg.seed % 10 == 3:
        ctypes.string_at(0)  # a real segmentation fault: reads address 0
    return quick_record(cfg)


def hangs_from_seed_2(cfg: TrialConfig) -> dict[str, Any]:
    if cfg.seed >= 2:
        marker = os.environ.get("BRICKFIT_TEST_HANG_MARKER")
        if marker:  # tells the test the hanging trial's process is running
            open(marker, "w").close()
        time.sleep(3600)
    return quick_record(cfg)
