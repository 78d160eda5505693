"""The thesis's test set-ups as frame sequences with ground truth (its sec. 5.1).

- :func:`detection_sequence`: a brick on the ground about 1 m ahead of a camera 0.70 m high
  (its Fig. 12), static, one yaw; the thesis tested 25 yaws from -90 to 90 degrees.
- :func:`approach_sequence`: the camera approaching the brick at constant speed from 2 m
  (its Figs. 13-14), with a fixed attitude, as on a moving base.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterator, Optional

import numpy as np

from brickfit import _core
from brickfit.sim.camera import Frame, RgbdCamera, look_at
from brickfit.sim.noise import KinectNoise
from brickfit.sim.scene import BrickScene, brick_on_ground

THESIS_CAMERA_HEIGHT = 0.70  # m
THESIS_DISTANCE = 1.0        # m
THESIS_YAWS_DEG = np.linspace(-90.0, 90.0, 25)
CAMERA_FPS = 30.0


@dataclass
class Sequence:
    """Frames of one brick (``body``) with the camera's poses; iterate to render them."""

    scene: BrickScene
    camera: RgbdCamera
    body: int
    T_world_cameras: list[np.ndarray]
    fps: float = CAMERA_FPS

    def __iter__(self) -> Iterator[Frame]:
        for k, T in enumerate(self.T_world_cameras):
            yield self.camera.render(self.scene, T, stamp=k / self.fps)

    def __len__(self) -> int:
        return len(self.T_world_cameras)

    def truth(self, frame: Frame) -> np.ndarray:
        """T_camera_brick of the tracked brick in that frame."""
        return frame.T_camera_brick[self.body]

    def close(self) -> None:
        self.scene.close()


def _scene_with_brick(brick: _core.Brick, distance: float, yaw: float, lateral: float,
                      renderer: str, plate: float) -> tuple[BrickScene, int]:
    scene = BrickScene(renderer=renderer)  # type: ignore[arg-type]
    body = scene.add_brick(brick, brick_on_ground(brick, distance, lateral, yaw), plate=plate)
    return scene, body


def detection_sequence(
    yaw: float,
    frames: int = 5,
    brick: Optional[_core.Brick] = None,
    distance: float = THESIS_DISTANCE,
    height: float = THESIS_CAMERA_HEIGHT,
    intrinsics: Optional[_core.CameraIntrinsics] = None,
    noise: Optional[KinectNoise] = KinectNoise(),
    seed: int = 0,
    renderer: str = "auto",
    plate: float = 0.0,
) -> Sequence:
    """A static camera ``height`` above the ground looking at a brick ``distance`` ahead
    (world x) with the given yaw (radians, about the world's z). The noise differs from
    frame to frame (seeded)."""
    brick = brick if brick is not None else _core.Brick.mbzirc("red")
    intrinsics = intrinsics if intrinsics is not None else _core.CameraIntrinsics()
    scene, body = _scene_with_brick(brick, distance, yaw, 0.0, renderer, plate)
    camera = RgbdCamera(intrinsics, noise=noise, seed=seed, renderer=renderer)  # type: ignore[arg-type]
    T = look_at([0.0, 0.0, height], [distance, 0.0, brick.height / 2])
    return Sequence(scene, camera, body, [T] * frames)


def approach_sequence(
    start: float = 2.0,
    end: float = 0.6,
    speed: float = 0.5,
    yaw: float = np.radians(30.0),
    brick: Optional[_core.Brick] = None,
    height: float = THESIS_CAMERA_HEIGHT,
    pitch: float = np.arctan2(THESIS_CAMERA_HEIGHT, 1.0),
    intrinsics: Optional[_core.CameraIntrinsics] = None,
    noise: Optional[KinectNoise] = KinectNoise(),
    seed: int = 0,
    fps: float = CAMERA_FPS,
    renderer: str = "auto",
    plate: float = 0.0,
) -> Sequence:
    """The camera moves straight at the brick at ``speed`` m/s from ``start`` to ``end``
    metres (horizontal distance to the brick's centre), keeping a fixed attitude pitched
    down by ``pitch`` radians, one frame every 1/fps s."""
    scene, camera, body, n = _approach(start, end, speed, fps, brick, yaw, intrinsics, noise, seed, renderer, plate)
    brick = brick if brick is not None else _core.Brick.mbzirc("red")
    poses = []
    for k in range(n):
        x = speed * k / fps
        eye = np.array([x, 0.0, height])
        poses.append(look_at(eye, eye + [np.cos(pitch), 0.0, -np.sin(pitch)]))
    return Sequence(scene, camera, body, poses, fps)


def _approach(start: float, end: float, speed: float, fps: float, brick: Optional[_core.Brick], yaw: float,
              intrinsics: Optional[_core.CameraIntrinsics], noise: Optional[KinectNoise], seed: int, renderer: str,
              plate: float) -> tuple[BrickScene, RgbdCamera, int, int]:
    """An approach's checks, scene (the brick ``start`` metres ahead), camera, the brick's
    body and the number of frames."""
    if not start > end > 0:
        raise ValueError(f"start, end: expected start > end > 0 m, got {start}, {end}")
    if speed <= 0:
        raise ValueError(f"speed: expected > 0 m/s, got {speed}")
    brick = brick if brick is not None else _core.Brick.mbzirc("red")
    intrinsics = intrinsics if intrinsics is not None else _core.CameraIntrinsics()
    scene, body = _scene_with_brick(brick, start, yaw, 0.0, renderer, plate)
    camera = RgbdCamera(intrinsics, noise=noise, seed=seed, renderer=renderer)  # type: ignore[arg-type]
    return scene, camera, body, int(np.floor((start - end) / speed * fps)) + 1


def sway_sequence(
    yaw: float = np.radians(90.0),
    brick: Optional[_core.Brick] = None,
    start: float = 2.4,
    end: float = 0.9,
    speed: float = 0.4,
    height: float = THESIS_CAMERA_HEIGHT,
    sway: float = 0.08,
    sway_hz: float = 0.7,
    roll: float = np.radians(2.5),
    pitch: float = np.radians(2.5),
    intrinsics: Optional[_core.CameraIntrinsics] = None,
    noise: Optional[KinectNoise] = KinectNoise(),
    seed: int = 0,
    fps: float = CAMERA_FPS,
    renderer: str = "auto",
    plate: float = 0.0,
) -> Sequence:
    """A camera on a robot driving at the brick over rough ground (beyond the thesis).

    The camera approaches from ``start`` to ``end`` metres (horizontal distance to the
    brick's centre) at ``speed`` m/s while it sways sideways by ``sway`` metres (amplitude)
    at ``sway_hz``, and rolls and pitches by up to ``roll`` / ``pitch`` radians (two sines of
    incommensurate frequencies each, seeded phases), aiming at the brick's centre all the
    while as a pan-tilt unit would. ``yaw``: the brick's yaw in the world (0: its length
    along the line of sight, seen end-on; pi/2: broadside)."""
    if sway < 0 or roll < 0 or pitch < 0 or sway_hz < 0:
        raise ValueError("sway, sway_hz, roll, pitch: expected amplitudes and frequency >= 0")
    scene, camera, body, n = _approach(start, end, speed, fps, brick, yaw, intrinsics, noise, seed, renderer, plate)
    brick = brick if brick is not None else _core.Brick.mbzirc("red")
    phases = np.random.default_rng(seed).uniform(0.0, 2.0 * np.pi, 5)
    target = np.array([start, 0.0, brick.height / 2])
    poses = []
    for k in range(n):
        t = k / fps
        eye = np.array([speed * t, sway * np.sin(2.0 * np.pi * sway_hz * t + phases[0]), height])
        T = look_at(eye, target)
        r = roll * 0.5 * (np.sin(2.0 * np.pi * 0.9 * t + phases[1]) + np.sin(2.0 * np.pi * 2.3 * t + phases[2]))
        p = pitch * 0.5 * (np.sin(2.0 * np.pi * 0.6 * t + phases[3]) + np.sin(2.0 * np.pi * 1.7 * t + phases[4]))
        cr, sr, cp, sp = np.cos(r), np.sin(r), np.cos(p), np.sin(p)
        R_roll = np.array([[cr, -sr, 0.0], [sr, cr, 0.0], [0.0, 0.0, 1.0]])   # about the optical axis
        R_pitch = np.array([[1.0, 0.0, 0.0], [0.0, cp, -sp], [0.0, sp, cp]])  # about the camera's x
        T[:3, :3] = T[:3, :3] @ R_pitch @ R_roll
        poses.append(T)
    return Sequence(scene, camera, body, poses, fps)
