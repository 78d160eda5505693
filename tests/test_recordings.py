"""`brickfit track` over recordings written with rosbags' own writers (ROS 1, ROS 2 sqlite3, ROS 2
MCAP; depth as 16UC1 millimetres and 32FC1 metres) and a TUM RGB-D folder, from rendered frames
whose truth is known; and the recordings' bad inputs."""

from __future__ import annotations

import json
import subprocess
import sys

import cv2
import numpy as np
import pytest

import brickfit
from brickfit.geometry import camera_mount, planar_transform
from brickfit.recordings import RecordingError, open_recording
from brickfit.recordings.track import quaternion_xyzw, run_track
from brickfit.sim import BrickScene, KinectNoise, RgbdCamera

rosbags = pytest.importorskip("rosbags")
from rosbags.typesys import Stores, get_typestore  # noqa: E402

from brickfit.recordings.writer import frame_messages, image_message, write_bag, write_sample  # noqa: E402

FRAMES = 8
TS = get_typestore(Stores.ROS2_HUMBLE)
POSITION_TOL = 0.015  # m


@pytest.fixture(scope="module")
def rendered():
    """8 frames of a red brick in front of the default mount (0.7 m, pitched 45 degrees)."""
    cam = brickfit.CameraIntrinsics()
    T_wc = camera_mount(0.7, np.radians(45.0))
    ahead = T_wc[:3, 2] * (T_wc[2, 3] / -T_wc[2, 2])  # where the optical axis meets the ground
    with BrickScene() as scene:
        brick = brickfit.Brick.mbzirc("red")
        scene.add_brick(brick, planar_transform(T_wc[0, 3] + ahead[0] + 0.2, T_wc[1, 3] + ahead[1], 0.1, 0.4))
        rgbd = RgbdCamera(cam, noise=KinectNoise(), seed=3)
        frames = [rgbd.render(scene, T_wc, stamp=10.0 + k / 30.0) for k in range(FRAMES)]
    truth = next(iter(frames[-1].T_camera_brick.values()))
    return cam, frames, truth


def _messages(cam, frames, colour_encoding="rgb8", depth_encoding="16UC1", extra_colour_topic=False):
    out = frame_messages(frames, cam, colour_encoding, depth_encoding)
    if extra_colour_topic:
        out += [("/other/image", "sensor_msgs/msg/Image", f.stamp, image_message(TS, f.stamp, f.rgb, "rgb8"))
                for f in frames]
    return out


def write_ros2(path, messages, storage="ros2"):
    write_bag(path, messages, storage)


def write_ros1(path, messages):
    write_bag(path, messages, "ros1")


def _check(out, truth, frames=FRAMES):
    lines = (out / "tracks.jsonl").read_text().splitlines()
    assert len(lines) == frames
    last = json.loads(lines[-1])
    red = [b for b in last["bricks"] if b["colour"] == "red" and b["valid"]]
    assert len(red) == 1
    assert np.linalg.norm(np.array(red[0]["translation"]) - truth[:3, 3]) < POSITION_TOL
    tum = list(out.glob("*_red.tum"))
    assert len(tum) == 1
    rows = [r.split() for r in tum[0].read_text().splitlines() if not r.startswith("#")]
    assert rows and all(len(r) == 8 for r in rows)
    t, q = np.array(rows[-1][1:4], float), np.array(rows[-1][4:], float)
    assert np.linalg.norm(t - truth[:3, 3]) < POSITION_TOL and np.linalg.norm(q) == pytest.approx(1.0)
    assert float(rows[-1][0]) == pytest.approx(10.0 + (FRAMES - 1) / 30.0, abs=1e-6)


@pytest.mark.parametrize("kind,colour,depth", [("ros2", "rgb8", "16UC1"), ("mcap", "bgr8", "32FC1"),
                                               ("ros1", "rgba8", "16UC1"), ("ros1", "bgra8", "32FC1")])
def test_bags_of_every_kind_are_tracked_against_the_truth(rendered, tmp_path, kind, colour, depth):
    cam, frames, truth = rendered
    msgs = _messages(cam, frames, colour, depth)
    if kind == "ros1":
        path = tmp_path / "rec.bag"
        write_ros1(path, msgs)
    else:
        path = tmp_path / "rec"
        write_ros2(path, msgs, kind)
    out = tmp_path / "out"
    summary = run_track(str(path), str(out), colours=["red"], progress=False)
    assert summary["source"]["rgb"] == "/camera/color/image_raw"
    assert summary["camera"]["fx"] == pytest.approx(cam.fx)
    _check(out, truth)


def test_a_tum_folder_is_tracked(rendered, tmp_path):
    cam, frames, truth = rendered
    folder = tmp_path / "tum"
    (folder / "rgb").mkdir(parents=True)
    (folder / "depth").mkdir()
    rgb_txt, depth_txt = ["# color images"], ["# depth maps"]
    for f in frames:
        name = f"{f.stamp:.6f}.png"
        cv2.imwrite(str(folder / "rgb" / name), f.rgb[:, :, ::-1])
        cv2.imwrite(str(folder / "depth" / name), np.round(f.depth * 5000.0).astype(np.uint16))
        rgb_txt.append(f"{f.stamp:.6f} rgb/{name}")
        depth_txt.append(f"{f.stamp + 0.003:.6f} depth/{name}")
    (folder / "rgb.txt").write_text("\n".join(rgb_txt) + "\n")
    (folder / "depth.txt").write_text("\n".join(depth_txt) + "\n")
    out = tmp_path / "out"
    proc = subprocess.run([sys.executable, "-m", "brickfit", "track", str(folder), "--out", str(out), "--colours",
                           "red,green", "--intrinsics", f"{cam.fx},{cam.fy},{cam.cx},{cam.cy}"],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    _check(out, truth)
    missing = subprocess.run([sys.executable, "-m", "brickfit", "track", str(folder), "--out", str(out)],
                             capture_output=True, text=True, timeout=60)
    assert missing.returncode == 1 and "--intrinsics" in missing.stderr


def test_bad_recordings_are_named(rendered, tmp_path):
    cam, frames, _ = rendered
    with pytest.raises(RecordingError, match="no such file"):
        open_recording(tmp_path / "nothing.bag")
    (tmp_path / "junk.bag").write_bytes(b"not a bag at all")
    with pytest.raises(RecordingError, match="not a readable"):
        open_recording(tmp_path / "junk.bag")
    # no image topic
    only_info = [m for m in _messages(cam, frames[:2]) if m[1] == "sensor_msgs/msg/CameraInfo"]
    write_ros2(tmp_path / "info_only", only_info)
    with pytest.raises(RecordingError, match="no sensor_msgs/Image"):
        open_recording(tmp_path / "info_only")
    # two colour topics: ambiguous, the candidates listed; naming one settles it
    write_ros2(tmp_path / "two", _messages(cam, frames[:2], extra_colour_topic=True))
    with pytest.raises(RecordingError, match=r"--rgb-topic.*/other/image"):
        open_recording(tmp_path / "two")
    assert open_recording(tmp_path / "two", rgb_topic="/other/image").rgb_topic == "/other/image"
    # an unsupported depth encoding
    msgs = _messages(cam, frames[:2])
    msgs = [(t, ty, s, image_message(TS, s, np.zeros((cam.height, cam.width), np.uint8), "mono8"))
            if "depth" in t else (t, ty, s, m) for t, ty, s, m in msgs]
    write_ros2(tmp_path / "mono8", msgs)
    with pytest.raises(RecordingError, match="--depth-topic"):
        open_recording(tmp_path / "mono8")
    rec = open_recording(tmp_path / "mono8", depth_topic="/camera/aligned_depth_to_color/image_raw")
    with pytest.raises(RecordingError, match="depth image: expected an encoding"):
        list(rec)
    # images whose size disagrees with the camera info: the frames before it are processed
    small = cv2.resize(frames[2].rgb, (320, 240))
    msgs = _messages(cam, frames[:3])
    msgs = [(t, ty, s, image_message(TS, s, small, "rgb8")) if t.endswith("color/image_raw") and s == frames[2].stamp
            else (t, ty, s, m) for t, ty, s, m in msgs]
    write_ros2(tmp_path / "sizes", msgs)
    out = tmp_path / "out_sizes"
    with pytest.raises(RecordingError, match="sizes disagree"):
        run_track(str(tmp_path / "sizes"), str(out), colours=["red"], progress=False)
    assert len((out / "tracks.jsonl").read_text().splitlines()) == 2
    assert "sizes disagree" in json.loads((out / "summary.json").read_text())["error"]
    with pytest.raises(ValueError, match="colours"):
        run_track(str(tmp_path / "two"), str(out), colours=["purple"])


def test_quaternions_are_unit_and_round_trip():
    rng = np.random.default_rng(0)
    for _ in range(50):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        x, y, z, w = q
        R = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                      [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                      [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
        got = np.array(quaternion_xyzw(R))
        assert np.allclose(got, q * np.sign(w), atol=1e-9)


def test_the_sample_recording_shows_its_two_bricks(tmp_path):
    path = write_sample(tmp_path / "sample", seconds=0.5, fps=10)
    summary = run_track(str(path), str(tmp_path / "out"), progress=False)
    assert summary["frames"] == 5
    last = json.loads((tmp_path / "out" / "tracks.jsonl").read_text().splitlines()[-1])["bricks"]
    assert {b["colour"] for b in last} == {"red", "blue"}
    assert any(b["valid"] and b["colour"] == "red" for b in last)


@pytest.mark.parametrize("mode", ["multi", "kf"])
def test_recorded_poses_equal_the_in_memory_trackers(rendered, tmp_path, mode):
    """32FC1 depth and rgb8 carry the rendered arrays bit for bit, so the recorded-then-tracked
    poses are the in-memory tracker's (stamps round-trip through nanoseconds: within 1e-6 m)."""
    from brickfit.recordings.track import make_tracker

    cam, frames, _ = rendered
    write_ros2(tmp_path / "rec", _messages(cam, frames, "rgb8", "32FC1"), "mcap")
    summary = run_track(str(tmp_path / "rec"), str(tmp_path / "out"), colours=["red", "blue"], progress=False,
                        mode=mode)
    assert summary["mode"] == mode and set(summary["stages_s"]) == {"read", "decode", "track", "write"}
    bricks = [brickfit.Brick.mbzirc(c) for c in ("red", "blue")]
    T_wc = camera_mount(0.7, np.radians(45.0))
    tracker = make_tracker(cam, bricks, mode, T_wc)
    lines = (tmp_path / "out" / "tracks.jsonl").read_text().splitlines()
    assert len(lines) == FRAMES
    compared = 0
    for f, line in zip(frames, lines):
        memory = {(t.id, t.colour): t for t in tracker.update(f.rgb, f.depth.astype(np.float32), stamp=f.stamp)}
        recorded = {(b["id"], b["colour"]): b for b in json.loads(line)["bricks"]}
        assert set(memory) == set(recorded)
        for key, t in memory.items():
            assert recorded[key]["valid"] == t.valid and recorded[key]["status"] == t.status
            assert np.linalg.norm(np.array(recorded[key]["translation"]) - t.pose[:3, 3]) < 1e-6
            q = np.array(recorded[key]["quaternion_xyzw"])
            assert abs(abs(float(q @ np.array(quaternion_xyzw(t.pose[:3, :3])))) - 1.0) < 1e-9  # the same rotation
            compared += 1
    assert compared >= FRAMES - 2  # the red brick at least, from its birth (the multi tracker confirms in 3 frames)


def test_every_nth_frame_and_the_single_tracker_mode(rendered, tmp_path):
    cam, frames, truth = rendered
    write_ros2(tmp_path / "rec", _messages(cam, frames), "mcap")
    proc = subprocess.run([sys.executable, "-m", "brickfit", "track", str(tmp_path / "rec"), "--out",
                           str(tmp_path / "out"), "--mode", "kf", "--colours", "red", "--every", "2"],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "frames/s" in proc.stdout and f"{FRAMES}/{FRAMES} frames" in proc.stderr
    lines = [json.loads(x) for x in (tmp_path / "out" / "tracks.jsonl").read_text().splitlines()]
    assert [round(x["stamp"], 4) for x in lines] == [round(f.stamp, 4) for f in frames[::2]]
    red = lines[-1]["bricks"]
    assert len(red) == 1 and red[0]["status"] == "tracked" and red[0]["visible_fraction"] is None
    assert np.linalg.norm(np.array(red[0]["translation"]) - frames[-2].T_camera_brick[next(iter(frames[-2].T_camera_brick))][:3, 3]) < POSITION_TOL
    with pytest.raises(ValueError, match="mode"):
        run_track(str(tmp_path / "rec"), str(tmp_path / "out2"), colours=["red"], mode="fast")
