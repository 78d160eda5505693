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


def test_a_wall_build_logs_the_robot_the_bricks_and_the_slots(tmp_path):
    """The first 5 s of a build of one red brick (its time per brick cut to the least, 5 s)
    into an .rrd: the robot every step, the wrist camera and every brick at 5 Hz, the
    slots once."""
    from brickfit.sim.wall import WallPattern
    from brickfit.wallbuild.loop import BuildConfig, run_build

    cfg = BuildConfig(seed=0, pattern=WallPattern((("red",),), (0,)), time_per_brick=5.0, width=320, height=240)
    record = run_build(cfg, rerun_save=str(tmp_path / "w.rrd"))
    n = rows(tmp_path / "w.rrd")
    steps = n["/world/robot/arm"]
    assert steps >= round(0.95 * record["sim_time_s"] * cfg.fps)
    assert n["/world/robot/base"] == 2 * steps  # its pose and its box
    assert n["/net/stage"] >= 1 and n["/plots/brick"] == steps
    assert n["/world/camera/rgb"] == record["rerun_images"] >= 1
    bricks = [k for k in n if k.startswith("/world/bricks/")]
    assert len(bricks) == 2  # the red pile: the brick and a spare (brickfit.wallbuild.arena.pile_rows)
    assert all(n[k] >= 20 for k in bricks)  # at 5 Hz over the build's 5 s
    assert sum(k.startswith("/world/wall/slot_") for k in n) == 1
