"""Colour and aligned depth frames, paired by their stamps, from a recording on disk.

- ROS 1 ``.bag`` files, ROS 2 bag folders (sqlite3 or MCAP storage) and ``.mcap`` files, read
  with rosbags' ``AnyReader``: ``sensor_msgs/Image`` colour (``rgb8``, ``bgr8``, ``rgba8``,
  ``bgra8``), aligned depth (``16UC1`` millimetres, as RealSense and Kinect drivers publish, or
  ``32FC1`` metres) and ``sensor_msgs/CameraInfo`` (K, width, height). Topics are found by their
  messages when the choice is unambiguous, else named.
- A TUM RGB-D folder: ``rgb.txt`` and ``depth.txt`` (``timestamp path`` lines), PNGs, depth
  16-bit at 5000 per metre; the intrinsics given.
"""

from __future__ import annotations

import time
from collections import deque
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterator, Optional

import cv2
import numpy as np
import numpy.typing as npt

from brickfit import _core

COLOUR_ENCODINGS = {"rgb8": (3, False), "bgr8": (3, True), "rgba8": (4, False), "bgra8": (4, True)}
DEPTH_ENCODINGS = {"16UC1": 0.001, "mono16": 0.001, "32FC1": 1.0}
TUM_DEPTH_SCALE = 5000.0  # TUM RGB-D: 16-bit depth PNGs, 5000 per metre
DEFAULT_TOLERANCE = 0.02  # s: colour and depth paired when their stamps differ by at most this


class RecordingError(ValueError):
    """A recording that cannot be read as asked: names what was wrong."""


@dataclass
class RgbdFrame:
    stamp: float                      # s, the colour image's header stamp
    rgb: npt.NDArray[np.uint8]        # (H, W, 3)
    depth: npt.NDArray[np.float32]    # (H, W) metres, 0 = no data


def colour_image(msg: Any) -> npt.NDArray[np.uint8]:
    enc = str(msg.encoding)
    if enc not in COLOUR_ENCODINGS:
        raise RecordingError(f"colour image: expected an encoding in {sorted(COLOUR_ENCODINGS)}, got {enc!r}")
    channels, bgr = COLOUR_ENCODINGS[enc]
    h, w, step = int(msg.height), int(msg.width), int(msg.step)
    data = np.frombuffer(bytes(msg.data) if not isinstance(msg.data, np.ndarray) else msg.data, np.uint8)
    if step < w * channels or data.size < h * step:
        raise RecordingError(f"colour image: {data.size} bytes for {w}x{h} {enc} with step {step}: truncated")
    img = data[: h * step].reshape(h, step)[:, : w * channels].reshape(h, w, channels)[:, :, :3]
    return np.ascontiguousarray(img[:, :, ::-1] if bgr else img)


def depth_image(msg: Any) -> npt.NDArray[np.float32]:
    enc = str(msg.encoding)
    if enc not in DEPTH_ENCODINGS:
        raise RecordingError(f"depth image: expected an encoding in {sorted(DEPTH_ENCODINGS)} (16UC1 in millimetres, "
                             f"32FC1 in metres), got {enc!r}")
    h, w, step = int(msg.height), int(msg.width), int(msg.step)
    dtype = np.dtype(np.float32 if enc == "32FC1" else np.uint16).newbyteorder(">" if msg.is_bigendian else "<")
    data = np.frombuffer(bytes(msg.data) if not isinstance(msg.data, np.ndarray) else msg.data, np.uint8)
    if step < w * dtype.itemsize or data.size < h * step:
        raise RecordingError(f"depth image: {data.size} bytes for {w}x{h} {enc} with step {step}: truncated")
    rows = data[: h * step].reshape(h, step)[:, : w * dtype.itemsize]
    raw = np.ascontiguousarray(rows).view(dtype).reshape(h, w)  # a view when the rows are packed
    if dtype.kind == "u":  # millimetres to metres in one pass (integers are finite)
        return np.multiply(raw, np.float32(DEPTH_ENCODINGS[enc]), dtype=np.float32)
    img = raw.astype(np.float32)  # a copy: the message's buffer is read-only
    img[~np.isfinite(img)] = 0.0
    return img


def _stamp(msg: Any) -> float:
    return float(msg.header.stamp.sec) + 1e-9 * float(msg.header.stamp.nanosec)


class Recording:
    """Frames of one recording (iterate), its camera (``camera``), what was chosen (``source``:
    the topics or files) and the seconds spent so far (``timing``: ``read``, reading and
    deserialising the messages or files; ``decode``, turning them into RGB and metres)."""

    camera: _core.CameraIntrinsics
    source: dict[str, str]
    timing: dict[str, float]
    colour_frames: int  # colour images in the recording (the frames, less those left unpaired)

    _every = 1

    def frames(self, every: int = 1) -> Iterator[RgbdFrame]:
        """Every ``every``-th paired frame, the others neither decoded nor returned."""
        self._every = every
        return iter(self)

    def __iter__(self) -> Iterator[RgbdFrame]:
        raise NotImplementedError

    def close(self) -> None:
        pass


class BagRecording(Recording):
    """A ROS 1 or ROS 2 bag, or an MCAP file, read with rosbags."""

    def __init__(self, path: Path, rgb_topic: Optional[str], depth_topic: Optional[str], info_topic: Optional[str],
                 tolerance: float) -> None:
        try:
            from rosbags.highlevel import AnyReader
        except ImportError as e:  # pragma: no cover - the extra is in the test set
            raise RecordingError("reading bags needs rosbags: pip install 'brickfit[bags]'") from e
        self.tolerance = tolerance
        self.timing = {"read": 0.0, "decode": 0.0}
        try:
            self.reader = AnyReader([path])
            self.reader.open()
        except Exception as e:
            raise RecordingError(f"{path}: not a readable ROS 1 / ROS 2 bag or MCAP file ({type(e).__name__}: {e})") from e
        conns = self.reader.connections
        images = sorted({c.topic for c in conns if c.msgtype == "sensor_msgs/msg/Image"})
        infos = sorted({c.topic for c in conns if c.msgtype == "sensor_msgs/msg/CameraInfo"})
        if not images:
            raise RecordingError(f"{path}: no sensor_msgs/Image topic (topics: "
                                 f"{sorted({c.topic + ' [' + c.msgtype + ']' for c in conns})})")
        encodings = {t: self._first(t).encoding for t in images}
        colour = [t for t in images if encodings[t] in COLOUR_ENCODINGS]
        depth = [t for t in images if encodings[t] in DEPTH_ENCODINGS]
        self.rgb_topic = self._choose("--rgb-topic", rgb_topic, colour, images, encodings)
        self.depth_topic = self._choose("--depth-topic", depth_topic, depth, images, encodings)
        if info_topic is None:
            if len(infos) != 1:
                near = [t for t in infos if t.rsplit("/", 1)[0] == self.rgb_topic.rsplit("/", 1)[0]]
                if len(near) != 1:
                    raise RecordingError(f"--info-topic: {'no' if not infos else 'several'} sensor_msgs/CameraInfo "
                                         f"topics, candidates {infos}")
                infos = near
            info_topic = infos[0]
        elif info_topic not in infos:
            raise RecordingError(f"--info-topic: {info_topic!r} is not a CameraInfo topic; candidates {infos}")
        self.info_topic = info_topic
        info = self._first(info_topic)
        k = np.asarray(info.k, dtype=np.float64).reshape(3, 3)
        self.camera = _core.CameraIntrinsics(fx=float(k[0, 0]), fy=float(k[1, 1]), cx=float(k[0, 2]),
                                             cy=float(k[1, 2]), width=int(info.width), height=int(info.height))
        self.source = {"rgb": self.rgb_topic, "depth": self.depth_topic, "info": self.info_topic, "path": str(path)}
        self.colour_frames = sum(int(c.msgcount) for c in conns if c.topic == self.rgb_topic)

    def _first(self, topic: str) -> Any:
        conns = [c for c in self.reader.connections if c.topic == topic]
        for conn, _, raw in self.reader.messages(connections=conns):
            return self.reader.deserialize(raw, conn.msgtype)
        raise RecordingError(f"{topic}: no message")

    @staticmethod
    def _choose(option: str, given: Optional[str], candidates: list[str], images: list[str],
                encodings: dict[str, str]) -> str:
        if given is not None:
            if given not in images:
                raise RecordingError(f"{option}: {given!r} is not an image topic; image topics {images}")
            return given
        if len(candidates) != 1:
            what = "colour" if "rgb" in option else "depth"
            raise RecordingError(f"{option}: {'no' if not candidates else 'several'} {what} image topics; candidates "
                                 f"{[f'{t} ({encodings[t]})' for t in (candidates or images)]}")
        return candidates[0]

    def __iter__(self) -> Iterator[RgbdFrame]:
        conns = [c for c in self.reader.connections if c.topic in (self.rgb_topic, self.depth_topic)]
        self._paired = 0
        depths: deque[tuple[float, Any]] = deque(maxlen=64)
        pending: deque[tuple[float, Any]] = deque()
        t0 = time.perf_counter()
        for conn, _, raw in self.reader.messages(connections=conns):
            msg = self.reader.deserialize(raw, conn.msgtype)
            if conn.topic == self.depth_topic:
                depths.append((_stamp(msg), msg))
            else:
                pending.append((_stamp(msg), msg))
            self.timing["read"] += time.perf_counter() - t0
            # a colour image is paired once no later depth can be nearer (depth came past it)
            while pending and depths and depths[-1][0] > pending[0][0] + self.tolerance:
                yield from self._pair(pending.popleft(), depths)
            t0 = time.perf_counter()
        while pending:
            yield from self._pair(pending.popleft(), depths)

    def _pair(self, colour: tuple[float, Any], depths: deque) -> Iterator[RgbdFrame]:
        stamp, msg = colour
        if not depths:
            return
        d_stamp, d_msg = min(depths, key=lambda d: abs(d[0] - stamp))
        if abs(d_stamp - stamp) > self.tolerance:
            return
        self._paired += 1
        if (self._paired - 1) % self._every:
            return
        t0 = time.perf_counter()
        rgb, depth = colour_image(msg), depth_image(d_msg)
        self.timing["decode"] += time.perf_counter() - t0
        if rgb.shape[:2] != (self.camera.height, self.camera.width) or depth.shape != rgb.shape[:2]:
            raise RecordingError(f"at {stamp:.3f} s: colour {rgb.shape[1]}x{rgb.shape[0]}, depth "
                                 f"{depth.shape[1]}x{depth.shape[0]}, camera info {self.camera.width}x"
                                 f"{self.camera.height}: sizes disagree")
        yield RgbdFrame(stamp, rgb, depth)

    def close(self) -> None:
        self.reader.close()


class TumRecording(Recording):
    """A TUM RGB-D folder (rgb.txt, depth.txt, PNGs; depth 5000 per metre)."""

    def __init__(self, path: Path, intrinsics: tuple[float, float, float, float], tolerance: float) -> None:
        self.path, self.tolerance = path, tolerance
        self.timing = {"read": 0.0, "decode": 0.0}
        self.rgb = self._list(path / "rgb.txt")
        self.depth = self._list(path / "depth.txt")
        if not self.rgb or not self.depth:
            raise RecordingError(f"{path}: rgb.txt and depth.txt list no image")
        first = cv2.imread(str(path / self.rgb[0][1]), cv2.IMREAD_COLOR)
        if first is None:
            raise RecordingError(f"{path}: could not read {self.rgb[0][1]}")
        fx, fy, cx, cy = intrinsics
        self.camera = _core.CameraIntrinsics(fx=fx, fy=fy, cx=cx, cy=cy, width=first.shape[1], height=first.shape[0])
        self.source = {"rgb": str(path / "rgb.txt"), "depth": str(path / "depth.txt"), "path": str(path)}
        self.colour_frames = len(self.rgb)

    @staticmethod
    def _list(path: Path) -> list[tuple[float, str]]:
        if not path.is_file():
            raise RecordingError(f"{path.parent}: no {path.name} (a TUM RGB-D folder has rgb.txt and depth.txt)")
        out = []
        for n, line in enumerate(path.read_text().splitlines(), 1):
            if not line.strip() or line.startswith("#"):
                continue
            parts = line.split()
            try:
                out.append((float(parts[0]), parts[1]))
            except (ValueError, IndexError) as e:
                raise RecordingError(f"{path}:{n}: expected 'timestamp filename', got {line!r}") from e
        return out

    def __iter__(self) -> Iterator[RgbdFrame]:
        d_stamps = np.array([s for s, _ in self.depth])
        paired = 0
        for stamp, name in self.rgb:
            k = int(np.argmin(np.abs(d_stamps - stamp)))
            if abs(d_stamps[k] - stamp) > self.tolerance:
                continue
            paired += 1
            if (paired - 1) % self._every:
                continue
            t0 = time.perf_counter()
            bgr = cv2.imread(str(self.path / name), cv2.IMREAD_COLOR)
            raw = cv2.imread(str(self.path / self.depth[k][1]), cv2.IMREAD_UNCHANGED)
            t1 = time.perf_counter()
            self.timing["read"] += t1 - t0
            if bgr is None or raw is None:
                raise RecordingError(f"{self.path}: could not read {name} or {self.depth[k][1]}")
            if raw.dtype != np.uint16 or raw.ndim != 2:
                raise RecordingError(f"{self.depth[k][1]}: expected a 16-bit one-channel depth PNG, got {raw.dtype} "
                                     f"with shape {raw.shape}")
            if bgr.shape[:2] != raw.shape or raw.shape != (self.camera.height, self.camera.width):
                raise RecordingError(f"{name}: colour {bgr.shape[1]}x{bgr.shape[0]}, depth {raw.shape[1]}x"
                                     f"{raw.shape[0]}, the first image {self.camera.width}x{self.camera.height}: "
                                     f"sizes disagree")
            frame = RgbdFrame(stamp, np.ascontiguousarray(bgr[:, :, ::-1]), raw.astype(np.float32) / TUM_DEPTH_SCALE)
            self.timing["decode"] += time.perf_counter() - t1
            yield frame


def open_recording(path: str | Path, rgb_topic: Optional[str] = None, depth_topic: Optional[str] = None,
                   info_topic: Optional[str] = None, intrinsics: Optional[tuple[float, float, float, float]] = None,
                   tolerance: float = DEFAULT_TOLERANCE) -> Recording:
    """The recording at ``path``: a TUM RGB-D folder (it has rgb.txt; needs ``intrinsics``
    (fx, fy, cx, cy) in pixels), else a ROS 1 bag, a ROS 2 bag folder or file, or an MCAP file."""
    p = Path(path)
    if not p.exists():
        raise RecordingError(f"{p}: no such file or folder")
    if not (isinstance(tolerance, (int, float)) and 0 < tolerance < 10):
        raise RecordingError(f"tolerance: expected seconds in (0, 10), got {tolerance!r}")
    if p.is_dir() and (p / "rgb.txt").exists():
        if intrinsics is None:
            raise RecordingError(f"{p}: a TUM RGB-D folder carries no intrinsics: give --intrinsics fx,fy,cx,cy")
        if len(intrinsics) != 4 or not all(np.isfinite(v) and v > 0 for v in intrinsics):
            raise RecordingError(f"--intrinsics: expected fx,fy,cx,cy (4 positive pixels), got {intrinsics!r}")
        return TumRecording(p, tuple(float(v) for v in intrinsics), tolerance)  # type: ignore[arg-type]
    return BagRecording(p, rgb_topic, depth_topic, info_topic, tolerance)
