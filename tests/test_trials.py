"""Grasp trials end to end (small camera for speed): the checked lift, retries, the guards'
purity, the strategy's blindness to the world, odometry drift, seeds, the runner."""

import gc
import json
import types
from dataclasses import replace

import numpy as np
import pytest

import brickfit
from brickfit.sim.camera import RgbdCamera
from brickfit.sim.kinematics import ArmKinematics
from brickfit.sim.robot import Robot
from brickfit.sim.scene import BrickScene, brick_on_ground
from brickfit.strategy import StrategyConfig, make_strategy
from brickfit.strategy.interface import CameraFrame, Sensors
from brickfit.trials import Scenario, TrialConfig, run_trial, run_trials, scaled_intrinsics
from brickfit.trials.interface import SimRobotInterface

SMALL = dict(width=320, height=240, timeout=12.0)


def reachable(root, limit=200_000):
    """Every object reachable from ``root`` through attributes (``__dict__`` and slots, of
    functions too), containers, bound methods, closures, defaults, partials, weak references and
    numpy arrays' bases; not through modules (a module-level name is reachable by anyone).
    pybullet's API is process-wide, so a client's number is all it takes to reach a world: the
    test below checks the only number the strategy holds is its own model's."""
    import collections
    import functools
    import weakref

    seen, stack, found = set(), [root], []
    while stack:
        assert len(seen) < limit, "the walk did not finish"
        obj = stack.pop()
        if id(obj) in seen or isinstance(obj, (types.ModuleType, type, str, bytes, int, float, bool)) or obj is None:
            continue
        seen.add(id(obj))
        found.append(obj)
        if isinstance(obj, (dict, types.MappingProxyType)):
            stack.extend(obj.keys())
            stack.extend(obj.values())
        elif isinstance(obj, (list, tuple, set, frozenset, collections.deque)):
            stack.extend(obj)
        if isinstance(obj, types.MethodType):
            stack.extend([obj.__self__, obj.__func__])
        if isinstance(obj, types.FunctionType):
            stack.extend(c.cell_contents for c in (obj.__closure__ or ()) if c.cell_contents is not None)
            stack.extend(obj.__defaults__ or ())
            stack.extend((obj.__kwdefaults__ or {}).values())
        if isinstance(obj, functools.partial):
            stack.extend([obj.func, obj.args, obj.keywords])
        if isinstance(obj, weakref.ref) and obj() is not None:
            stack.append(obj())
        if isinstance(obj, weakref.finalize):
            info = obj.peek()
            if info:
                stack.extend(info)
        if isinstance(obj, np.ndarray) and obj.base is not None:
            stack.append(obj.base)
        if hasattr(obj, "__dict__"):
            stack.append(vars(obj))
        for klass in type(obj).__mro__:
            for slot in getattr(klass, "__slots__", ()):
                if isinstance(slot, str) and hasattr(obj, slot):
                    stack.append(getattr(obj, slot))
    return found


WORLD = (BrickScene, Robot, RgbdCamera)


def test_the_strategy_cannot_reach_the_world():
    """Walks everything the strategy object holds: no scene, no simulated robot, no camera,
    and its kinematic model lives in a pybullet client other than the world's."""
    red = brickfit.Brick.mbzirc("red")
    intr = scaled_intrinsics(160, 120)
    with BrickScene(renderer="tiny") as scene:
        scene.add_brick(red, brick_on_ground(red, 1.5, 0.0, 0.0), plate=0.8)
        robot = Robot(scene)
        camera = RgbdCamera(intr, seed=0, renderer="tiny")
        kinematics = ArmKinematics()
        iface = SimRobotInterface(kinematics)
        strategy = make_strategy("nonstop", iface, red, (1.5, 0.0), intr)
        for k in range(3):
            f = camera.render(scene, robot.T_world_camera(), stamp=k / 30)
            iface.publish(Sensors(k / 30, robot.T_world_base(), robot.arm_angles(), False, False,
                                  CameraFrame(f.rgb, f.depth, f.T_world_camera, f.stamp)))
            strategy.tick()
        objects = reachable(strategy)
        kinds = {type(o).__name__ for o in objects}
        # The walk does see what the strategy holds (so this test can fail) ...
        assert {"SimRobotInterface", "ArmKinematics", "Tracker", "BrickEstimator", "PetriNet", "Sensors"} <= kinds
        # ... and none of the world.
        assert not any(isinstance(o, WORLD) for o in objects)
        assert all(o.client != scene.client for o in objects if isinstance(o, ArmKinematics))
        assert iface.read().magnet_contact is False
        robot.close()
        kinematics.close()


@pytest.mark.parametrize("strategy, seed, drift, max_offset, delay", [
    ("paper", 2, 0.0, 0.08, False), ("nonstop", 2, 0.0, 0.04, False), ("nonstop", 3, 0.05, 0.06, True)])
def test_one_trial_grasps_and_lifts(strategy, seed, drift, max_offset, delay):
    """The magnet ends on the plate (its half-width is 8 cm): within 4 cm of its centre with
    exact odometry, 6 cm with 5 cm/m of drift."""
    r = run_trial(TrialConfig(seed=seed, strategy=strategy, delay_by_compute=delay, odometry_drift=drift, **SMALL))
    assert r["delay_by_compute"] is delay
    assert r["success"] and r["strategy_says_done"], (r["final_stage"], r["reason"], r["firings"])
    assert r["attempts"] == 1, r["reason"]  # no silent retry
    assert 1.0 < r["time_to_attach_s"] < r["time_to_lift_s"] < 8.0
    assert r["final_offset_norm_m"] < max_offset
    assert r["tracker_valid_share"] > 0.3
    names = [f["transition"] for f in r["firings"]]
    assert names[0] == "found" and names[-3:] == ["at_grasp_pose", "attached", "lifted"]
    if strategy == "paper":
        assert names.index("close") < names.index("converged") < names.index("at_grasp_pose")
    else:
        assert "close" not in names and "in_reach" in names
    json.dumps(r)  # the record is JSON as it is


def test_at_the_end_of_a_real_trial_the_strategy_holds_nothing_of_the_world():
    """The same walk from the strategy of a whole trial (lifted, after retries' code paths
    were set up): no scene, robot, camera, odometry or score, and every array it was handed
    read-only (a copy, not the simulator's memory)."""
    from brickfit.trials.odometry import WheelOdometry
    from brickfit.trials.scoring import Score

    held = {}

    def observe(p):
        held.setdefault("p", p)
        if p.sensors.frame is not None:  # the last frame it was sent (none from the grip on)
            held["frame"] = p.sensors.frame

    r = run_trial(TrialConfig(seed=3, strategy="nonstop", **SMALL), observer=observe)
    assert r["success"], r["reason"]
    assert held["p"].sensors.frame is None  # the lift reads no frame: the camera did not render
    objects = reachable(held["p"]) + reachable(held["frame"])
    assert {"SimRobotInterface", "ArmKinematics", "Sensors", "CameraFrame"} <= {type(o).__name__ for o in objects}
    assert not any(isinstance(o, (*WORLD, WheelOdometry, Score)) for o in objects)
    sensors, frame = held["p"].sensors, held["frame"]
    for a in (sensors.T_odom_base, sensors.arm_q, frame.rgb, frame.depth, frame.T_odom_camera):
        assert not a.flags.writeable


def test_every_guard_evaluated_twice_changes_nothing():
    """At every step of a whole trial, all guards of the net (enabled or not) evaluated twice
    give the same answers and leave the strategy's state digest as it was; and the engine's
    own check (``check_guards``) runs on every evaluation it makes."""
    checked = []

    def observe(policy):
        before = policy.state_digest()
        first = policy.net.evaluate_guards(policy)
        second = policy.net.evaluate_guards(policy)
        assert first == second
        assert policy.state_digest() == before
        checked.append(sum(first.values()))

    r = run_trial(TrialConfig(seed=4, strategy="nonstop", **SMALL), check_guards=True, observer=observe)
    assert r["success"], r["reason"]
    assert len(checked) > 30 and max(checked) >= 1  # some guards did hold along the way


def test_a_lost_grip_is_sensed_and_retried(monkeypatch):
    """The simulated magnet lets the brick slip 0.2 s (6 control steps) after its first grip:
    the strategy senses the lost contact, releases, backs off, finds the brick again and lifts
    it at the second attempt."""
    original = Robot.update_magnet
    state = {"held_steps": 0, "slips": 0}

    def slipping(self):
        original(self)
        state["held_steps"] = state["held_steps"] + 1 if self.held is not None else 0
        if state["slips"] == 0 and state["held_steps"] > 6:
            state["slips"] += 1
            self._release()

    monkeypatch.setattr(Robot, "update_magnet", slipping)
    r = run_trial(TrialConfig(seed=2, strategy="nonstop", **{**SMALL, "timeout": 20.0}))
    names = [f["transition"] for f in r["firings"]]
    assert state["slips"] == 1
    assert "lift_failed" in names and "retreated" in names and names.count("attached") == 2, names
    assert r["success"] and r["attempts"] == 2 and "attempt 1" in r["reason"], r["reason"]
    assert r["time_to_first_attach_s"] < r["time_to_attach_s"] < r["time_to_lift_s"]


def test_the_net_gives_up_after_its_attempts(monkeypatch):
    monkeypatch.setattr(Robot, "plate_contact", lambda self, body: False)  # the magnet never finds the plate
    r = run_trial(TrialConfig(seed=2, strategy="nonstop", **{**SMALL, "timeout": 25.0}),
                  StrategyConfig(max_attempts=2))
    names = [f["transition"] for f in r["firings"]]
    assert not r["success"] and r["final_stage"] == "failed"
    assert names.count("grip_missed") == 1 and names[-1] == "give_up_grip", names
    assert r["attempts"] == 2 and r["reason"] == "no magnet contact, attempt 2 of 2"
    assert r["time_to_attach_s"] is None


def test_seeds_are_independent_streams_and_recorded():
    s = Scenario.sample(TrialConfig(seed=2000))
    assert s.seeds["trial"] == 2000
    assert len({s.seeds["scenario"], s.seeds["camera"], s.seeds["odometry"]}) == 3
    assert Scenario.sample(TrialConfig(seed=2000)) .seeds == s.seeds
    assert Scenario.sample(TrialConfig(seed=2001)).distance != s.distance


def test_runner_writes_lines_summary_pictures_and_video(tmp_path):
    import cv2

    summary = run_trials(1, "paper", seed=2, out=str(tmp_path), base=TrialConfig(**SMALL), progress=False,
                         video=True)
    assert summary["n"] == 1 and summary["successes"] == 1 and summary["success_rate"] == 1.0
    assert summary["first_seed"] == 2 and summary["config"]["odometry_drift"] == 0.02
    lines = (tmp_path / "trials.jsonl").read_text().splitlines()
    assert len(lines) == 1 and json.loads(lines[0])["seed"] == 2
    written = json.loads((tmp_path / "summary.json").read_text())
    assert written["median_time_to_lift_s"] > written["median_time_to_attach_s"] > 0
    for name in ("distance.png", "offsets.png"):
        assert (tmp_path / name).read_bytes()[:4] == b"\x89PNG"
    video = cv2.VideoCapture(str(tmp_path / "trial_2.avi"))
    ok, frame = video.read()
    assert ok and frame.shape == (240, 320 + 320, 3)  # the wrist camera beside the third-person view
    record = json.loads(lines[0])
    # every camera frame of the trial, at the camera's rate
    assert int(video.get(cv2.CAP_PROP_FRAME_COUNT)) == record["video_frames"] > 30
    assert video.get(cv2.CAP_PROP_FPS) == pytest.approx(30.0)
    assert record["video_frames"] >= round(0.95 * record["sim_time_s"] * 30)
    # the third-person half shows the scene (the robot is yellow), not a blank image
    third = cv2.cvtColor(frame[:, 320:], cv2.COLOR_BGR2HSV)
    assert ((third[..., 0] > 20) & (third[..., 0] < 35) & (third[..., 1] > 120)).sum() > 200
    with pytest.raises(ValueError, match="n: expected at least 1"):
        run_trials(0, "paper")


def test_filming_a_trial_leaves_the_trial_as_it_is(tmp_path):
    """The film renders the steps the strategy does not read with a camera of its own, so a
    filmed trial's record is the unfilmed one's (but for the wall-clock fields and the count)."""
    from brickfit.trials.runner import WALL_CLOCK_FIELDS

    cfg = TrialConfig(seed=5, strategy="nonstop", **SMALL)
    plain = run_trial(cfg)
    filmed = run_trial(cfg, video=str(tmp_path / "t.avi"))
    assert plain["video_frames"] is None and filmed["video_frames"] == filmed["control_steps"] > 30
    assert filmed["frames_rendered"] < filmed["control_steps"]  # the grip and the lift read no frame
    skip = set(WALL_CLOCK_FIELDS) | {"video_frames"}
    assert {k: v for k, v in plain.items() if k not in skip} == {k: v for k, v in filmed.items() if k not in skip}
    # a video that cannot be written is a warning, not a failed trial
    broken = run_trial(replace(cfg, timeout=2.0), video=str(tmp_path / "no" / "such" / "dir" / "t.avi"))
    assert "could not open" in broken["video_error"] and broken["video_frames"] is None


def test_a_trial_with_the_painted_appearance_lifts_the_brick():
    rec = run_trial(TrialConfig(seed=3, strategy="nonstop", appearance="painted", **SMALL))
    assert rec["success"] and rec["appearance"] == "painted", rec["reason"]
    gc.collect()


def test_a_trial_is_deterministic_for_its_seed():
    a = run_trial(TrialConfig(seed=5, strategy="nonstop", **SMALL))
    b = run_trial(TrialConfig(seed=5, strategy="nonstop", **SMALL))
    for key in ("success", "time_to_attach_s", "final_offset_m", "firings", "trace", "odometry_error_m"):
        assert a[key] == b[key], key
    gc.collect()


@pytest.mark.parametrize("kwargs, message", [({"strategy": "fast"}, "strategy: expected"),
                                             ({"colour": "pink"}, "colour: expected"),
                                             ({"odometry_drift": -0.1}, "odometry_drift: expected"),
                                             ({"appearance": "cartoon"}, "appearance: expected")])
def test_bad_trial_configs_are_rejected(kwargs, message):
    with pytest.raises(ValueError, match=message):
        TrialConfig(**kwargs)


@pytest.mark.parametrize("drift", [0.0, 0.02, 0.05])
def test_odometry_drifts_by_its_metres_per_metre(drift):
    """Driven 1 m straight in 100 steps, then turned by 90 degrees in place: the position is off
    by about 1.1 D (D along, D/2 across), and the heading by about D (per metre) plus D of the turn."""
    from brickfit.geometry import planar_transform
    from brickfit.trials.odometry import WheelOdometry

    start = planar_transform(1.0, 2.0, 0.25, 0.3)
    odo = WheelOdometry(start, drift, np.random.default_rng(7))
    for k in range(1, 101):
        odo.update(start @ planar_transform(k / 100, 0.0, 0.0, 0.0))
    error, heading = odo.error(start @ planar_transform(1.0, 0.0, 0.0, 0.0))
    assert error == pytest.approx(np.hypot(drift, drift / 2), abs=0.1 * drift + 1e-9)
    assert abs(heading) == pytest.approx(drift, abs=0.1 * drift + 1e-9)
    assert odo.distance_driven == pytest.approx(1.0)
    for k in range(1, 31):
        odo.update(start @ planar_transform(1.0, 0.0, 0.0, np.pi / 2 * k / 30))
    _, heading = odo.error(start @ planar_transform(1.0, 0.0, 0.0, np.pi / 2))
    assert abs(heading) <= drift + np.pi / 2 * drift + 1e-9
    with pytest.raises(ValueError, match="drift: expected"):
        WheelOdometry(start, -0.1, np.random.default_rng(0))


def test_the_fast_camera_gives_the_frames_and_the_record_of_the_plain_one(monkeypatch):
    """The camera's fast paths (the noise model's arithmetic in blocks, the EGL renderer spared
    its default texture's mipmaps) against the plain ones (the noise formulas as first written,
    tests/test_noise.py; the renderer's own mipmaps), over the first 2.5 s of a trial: every
    frame the strategy got, bit for bit, and the record field by field but the wall-clock ones."""
    import hashlib

    import brickfit.trials.loop as loop
    from brickfit.sim.noise import KinectNoise
    from test_noise import reference_apply

    def run(plain: bool):
        hashes = []

        class Camera(RgbdCamera):
            def __init__(self, *args, **kwargs):
                super().__init__(*args, skip_mipmaps=not plain, **kwargs)

            def render(self, *args, **kwargs):
                f = super().render(*args, **kwargs)
                hashes.append(hashlib.sha1(f.rgb.tobytes() + f.depth.tobytes()).hexdigest())
                return f

        with monkeypatch.context() as m:
            m.setattr(loop, "RgbdCamera", Camera)
            if plain:
                m.setattr(KinectNoise, "apply", reference_apply)
            rec = run_trial(TrialConfig(seed=2, strategy="nonstop", width=320, height=240, timeout=2.5))
        for key in ("wall_s", "tracker_estimates_per_s"):
            rec.pop(key)
        return rec, hashes

    (fast, fast_frames), (plain, plain_frames) = run(False), run(True)
    assert len(fast_frames) == len(plain_frames) > 60
    assert fast_frames == plain_frames
    assert len(fast["firings"]) >= 3 and fast["tracker_valid_share"] > 0.3  # the tracker saw the brick
    assert fast == plain
    gc.collect()
