"""The rerun view (brickfit.viewer): `--rerun-save FILE.rrd` of brickfit demo, track and trials
writes what the tracker saw, read back here with rerun's own reader; without rerun-sdk, a
message says what to install."""

from __future__ import annotations

import subprocess
import sys
from collections import Counter

import pytest

rr = pytest.importorskip("rerun")
from rerun.chunk import RrdReader  # noqa: E402

from brickfit.trials import TrialConfig  # noqa: E402
from brickfit.trials.loop import run_trial  # noqa: E402


def rows(path) -> Counter:
    """Rows logged per entity path in an .rrd file."""
    n: Counter = Counter()
    for chunk in RrdReader(str(path)).stream():
        n[chunk.entity_path] += chunk.num_rows
    return n


def test_the_demo_logs_images_points_boxes_and_errors(tmp_path):
    out = tmp_path / "demo.rrd"
    proc = subprocess.run([sys.executable, "-m", "brickfit", "demo", "--frames", "6", "--out", str(tmp_path / "d"),
                           "--rerun-save", str(out)], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    n = rows(out)
    for entity in ("/world/camera/rgb", "/world/camera/depth", "/world/camera/mask", "/world/points",
                   "/plots/distance_m", "/plots/error/centre_mm"):
        assert n[entity] == 6, (entity, n)
    assert n["/world/bricks/estimate"] >= 6 and n["/world/truth/brick"] >= 6


@pytest.mark.parametrize("mode", ["kf", "multi"])
def test_a_recording_tracked_into_rerun(tmp_path, mode):
    pytest.importorskip("rosbags")
    from brickfit.recordings.track import run_track
    from brickfit.recordings.writer import write_sample

    bag = write_sample(tmp_path / "sample", seconds=0.5, fps=10)
    run_track(str(bag), str(tmp_path / "out"), colours=["red", "blue"], progress=False, mode=mode,
              rerun_save=str(tmp_path / "track.rrd"))
    n = rows(tmp_path / "track.rrd")
    for entity in ("/world/camera/rgb", "/world/camera/depth", "/world/camera/mask", "/world/points",
                   "/plots/bricks/valid"):
        assert n[entity] == 5, (entity, n)
    # the red brick's box: every frame with the single tracker; from its birth (3 frames) with the multi
    boxes = [k for k in n if k.startswith("/world/bricks/") and k.endswith("_red")]
    assert len(boxes) == 1 and n[boxes[0]] >= (5 if mode == "kf" else 3)


def test_a_trial_logs_the_robot_and_the_nets_stages(tmp_path):
    record = run_trial(TrialConfig(seed=2, width=320, height=240, timeout=12.0), rerun_save=str(tmp_path / "t.rrd"))
    assert record["success"]
    n = rows(tmp_path / "t.rrd")
    frames = n["/world/camera/rgb"]
    assert frames >= round(0.95 * record["sim_time_s"] * 30)
    assert n["/world/robot/arm"] == frames and n["/plots/error/centre_mm"] > frames // 2
    assert n["/net/stage"] >= 4  # search/track ... lift: a line each time the stage changes
