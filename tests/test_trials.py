"""Grasp trials end to end (small camera for speed), and the strategy's blindness to the world."""

import ast
import json
from pathlib import Path

import pytest

import brickfit.strategy.grasp as grasp
from brickfit.sim.trial import SimRobotInterface, TrialConfig, run_trial
from brickfit.trials import run_trials

SMALL = dict(width=320, height=240, timeout=12.0)


def test_the_strategy_cannot_see_the_world():
    """Structural: the strategy module imports neither pybullet nor the scene, and the robot
    interface it gets holds no public handle on the world."""
    tree = ast.parse(Path(grasp.__file__).read_text())
    imported = {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
    imported |= {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
    assert not any(m and ("pybullet" in m or m.startswith("brickfit.sim")) for m in imported), imported
    public = {n for n in dir(SimRobotInterface) if not n.startswith("_")}
    assert public == {"T_world_base", "drive", "set_arm", "arm_settled", "solve_ik", "T_world_magnet",
                      "magnet", "latest_frame"}


@pytest.mark.parametrize("strategy, seed, max_offset, delay", [("paper", 2, 0.08, False), ("nonstop", 2, 0.03, False),
                                                              ("nonstop", 3, 0.03, True)])
def test_one_trial_grasps_and_lifts(strategy, seed, max_offset, delay):
    r = run_trial(TrialConfig(seed=seed, strategy=strategy, delay_by_compute=delay, **SMALL))
    assert r["delay_by_compute"] is delay
    assert r["success"], (r["final_stage"], r["firings"])
    assert 1.0 < r["time_to_grasp_s"] < 8.0
    assert r["final_offset_norm_m"] < max_offset
    assert r["tracker_valid_share"] > 0.3
    names = [f["transition"] for f in r["firings"]]
    assert names[0] == "found" and "attached" in names
    if strategy == "paper":
        assert names.index("close") < names.index("converged") < names.index("at_grasp_pose")
    else:
        assert "close" not in names and "in_reach" in names
    json.dumps(r)  # the record is JSON as it is


def test_runner_writes_lines_summary_pictures_and_video(tmp_path):
    import cv2

    summary = run_trials(1, "paper", seed=2, out=str(tmp_path), base=TrialConfig(**SMALL), progress=False,
                         video=True)
    assert summary["n"] == 1 and summary["successes"] == 1 and summary["success_rate"] == 1.0
    lines = (tmp_path / "trials.jsonl").read_text().splitlines()
    assert len(lines) == 1 and json.loads(lines[0])["seed"] == 2
    assert json.loads((tmp_path / "summary.json").read_text())["median_time_to_grasp_s"] > 0
    for name in ("distance.png", "offsets.png"):
        assert (tmp_path / name).read_bytes()[:4] == b"\x89PNG"
    video = cv2.VideoCapture(str(tmp_path / "trial_2.avi"))
    ok, frame = video.read()
    assert ok and frame.shape == (240, 320, 3)
    assert int(video.get(cv2.CAP_PROP_FRAME_COUNT)) > 10
    with pytest.raises(ValueError, match="n: expected at least 1"):
        run_trials(0, "paper")


def test_a_trial_is_deterministic_for_its_seed():
    a = run_trial(TrialConfig(seed=5, strategy="nonstop", **SMALL))
    b = run_trial(TrialConfig(seed=5, strategy="nonstop", **SMALL))
    for key in ("success", "time_to_grasp_s", "final_offset_m", "firings", "trace"):
        assert a[key] == b[key], key
