"""Recordings written from rendered frames with rosbags' own writers: ROS 1 bags, ROS 2 bags
(sqlite3 or MCAP storage), as a RealSense-style driver publishes them (colour, depth aligned to
colour, camera info). For tests and the package's sample (``brickfit sample``)."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Iterable, Literal

import numpy as np

from brickfit import _core

TOPICS = {"rgb": "/camera/color/image_raw", "depth": "/camera/aligned_depth_to_color/image_raw",
          "info": "/camera/color/camera_info"}
Kind = Literal["ros1", "ros2", "mcap"]


def _typestore():
    from rosbags.typesys import Stores, get_typestore

    return get_typestore(Stores.ROS2_HUMBLE)


def _header(ts, stamp: float, frame_id: str = "camera_color_optical_frame"):
    sec = int(stamp)
    return ts.types["std_msgs/msg/Header"](
        stamp=ts.types["builtin_interfaces/msg/Time"](sec=sec, nanosec=int(round((stamp - sec) * 1e9))), frame_id=frame_id)


def image_message(ts, stamp: float, array: np.ndarray, encoding: str):
    """A sensor_msgs/Image of ``array`` (uint8 colour or uint16 / float32 depth)."""
    h = array.shape[0]
    data = np.ascontiguousarray(array).view(np.uint8).reshape(-1)
    return ts.types["sensor_msgs/msg/Image"](header=_header(ts, stamp), height=h, width=array.shape[1],
                                             encoding=encoding, is_bigendian=0, step=data.size // h, data=data)


def info_message(ts, stamp: float, camera: _core.CameraIntrinsics):
    k = np.array([camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1], float)
    roi = ts.types["sensor_msgs/msg/RegionOfInterest"](x_offset=0, y_offset=0, height=0, width=0, do_rectify=False)
    return ts.types["sensor_msgs/msg/CameraInfo"](
        header=_header(ts, stamp), height=camera.height, width=camera.width, distortion_model="plumb_bob",
        d=np.zeros(5), k=k, r=np.eye(3).reshape(-1),
        p=np.concatenate([k.reshape(3, 3), np.zeros((3, 1))], axis=1).reshape(-1), binning_x=0, binning_y=0, roi=roi)


def depth_millimetres(depth: np.ndarray) -> np.ndarray:
    """Depth in metres (0 or NaN: none) as a driver's 16UC1 image: uint16 millimetres."""
    return np.round(np.nan_to_num(depth) * 1000.0).clip(0, 65535).astype(np.uint16)


def frame_messages(frames: Iterable[Any], camera: _core.CameraIntrinsics, colour_encoding: str = "rgb8",
                   depth_encoding: str = "16UC1", depth_delay: float = 0.004) -> list[tuple[str, str, float, Any]]:
    """(topic, msgtype, stamp, message) for each rendered frame (``.rgb``, ``.depth``, ``.stamp``):
    colour, depth ``depth_delay`` s later (as drivers stamp them apart) and camera info."""
    ts = _typestore()
    out = []
    for f in frames:
        rgb = f.rgb
        if colour_encoding in ("bgr8", "bgra8"):
            rgb = rgb[:, :, ::-1]
        if colour_encoding in ("rgba8", "bgra8"):
            rgb = np.concatenate([rgb, np.full(rgb.shape[:2] + (1,), 255, np.uint8)], axis=2)
        if depth_encoding == "16UC1":
            depth = depth_millimetres(f.depth)
        elif depth_encoding == "32FC1":
            depth = f.depth.astype(np.float32)
        else:
            raise ValueError(f"depth_encoding: expected '16UC1' or '32FC1', got {depth_encoding!r}")
        t = float(f.stamp)
        out.append((TOPICS["rgb"], "sensor_msgs/msg/Image", t, image_message(ts, t, rgb, colour_encoding)))
        out.append((TOPICS["depth"], "sensor_msgs/msg/Image", t + depth_delay,
                    image_message(ts, t + depth_delay, depth, depth_encoding)))
        out.append((TOPICS["info"], "sensor_msgs/msg/CameraInfo", t, info_message(ts, t, camera)))
    return out


def write_bag(path: str | Path, messages: list[tuple[str, str, float, Any]], kind: Kind = "mcap") -> Path:
    """Writes the messages: ``kind`` "ros1" (a .bag file), "ros2" (a sqlite3 bag folder) or
    "mcap" (a ROS 2 bag folder with MCAP storage)."""
    ts = _typestore()
    path = Path(path)
    if kind == "ros1":
        from rosbags.rosbag1 import Writer as Writer1

        with Writer1(path) as w:
            conns: dict[str, Any] = {}
            for topic, msgtype, t, msg in messages:
                if topic not in conns:
                    conns[topic] = w.add_connection(topic, msgtype, typestore=ts)
                w.write(conns[topic], int(round(t * 1e9)), ts.serialize_ros1(msg, msgtype))
        return path
    if kind not in ("ros2", "mcap"):
        raise ValueError(f"kind: expected 'ros1', 'ros2' or 'mcap', got {kind!r}")
    from rosbags.rosbag2 import StoragePlugin, Writer as Writer2

    with Writer2(path, version=9, storage_plugin=StoragePlugin.MCAP if kind == "mcap" else StoragePlugin.SQLITE3) as w:
        conns = {}
        for topic, msgtype, t, msg in messages:
            if topic not in conns:
                conns[topic] = w.add_connection(topic, msgtype, typestore=ts)
            w.write(conns[topic], int(round(t * 1e9)), ts.serialize_cdr(msg, msgtype))
    return path


def sample_frames(seconds: float = 2.0, fps: float = 10.0, seed: int = 0) -> tuple[_core.CameraIntrinsics, list]:
    """The sample's rendered frames (brickfit.sim Frames): a camera 0.7 m high, pitched 45
    degrees down (``brickfit track``'s default mount), over a red and a blue brick, 640x480
    with Kinect-like noise, at ``fps`` for ``seconds``, stamps from 100 s."""
    from brickfit.geometry import camera_mount, planar_transform
    from brickfit.sim import BrickScene, KinectNoise, RgbdCamera

    camera = _core.CameraIntrinsics()
    T_wc = camera_mount(0.7, np.radians(45.0))
    with BrickScene() as scene:
        scene.add_brick(_core.Brick.mbzirc("red"), planar_transform(0.9, -0.15, 0.1, 0.4))
        scene.add_brick(_core.Brick.mbzirc("blue"), planar_transform(1.35, 0.25, 0.1, 1.2))
        rgbd = RgbdCamera(camera, noise=KinectNoise(), seed=seed)
        frames = [rgbd.render(scene, T_wc, stamp=100.0 + k / fps) for k in range(max(1, int(round(seconds * fps))))]
    return camera, frames


def write_sample(path: str | Path, seconds: float = 2.0, fps: float = 10.0, seed: int = 0, kind: Kind = "mcap") -> Path:
    """The package's sample (:func:`sample_frames`) written as a RealSense-style recording
    (colour rgb8, depth 16UC1 aligned, camera info)."""
    camera, frames = sample_frames(seconds, fps, seed)
    return write_bag(path, frame_messages(frames, camera), kind)
