"""MBZIRC-like stockpiles and camera sequences past them (many bricks, docs/multi_tracking.md).

MBZIRC 2020's ground robots took bricks from stockpiles: same-colour bricks side by side in
rows (their long faces touching), in four colours (red 0.30 m, green 0.60 m, blue 1.20 m,
orange 1.80 m; all 0.20 x 0.20 m in section). :func:`stockpile_scene` lays such rows on the
ground, a second layer on some, with seeded small offsets; :func:`stockpile_sequence` drives a
camera past it at 0.5 m/s while turning to keep it in view, :func:`stockpile_approach_sequence`
towards it; :func:`occlusion_sequence` moves a
camera sideways so that a pillar hides a brick for about a second.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Iterator, Optional

import numpy as np
import numpy.typing as npt

from brickfit import _core
from brickfit.sim.camera import Frame, RgbdCamera, look_at
from brickfit.sim.noise import KinectNoise
from brickfit.geometry import planar_transform
from brickfit.sim.scene import BrickScene

ROW_GAP = 0.35        # m between rows
TOUCH_GAP = 0.001     # m between bricks side by side (touching, as laid by hand)
# (colour, bricks in the row's first layer, bricks on top of them): 14 bricks by default
DEFAULT_ROWS: tuple[tuple[str, int, int], ...] = (("red", 4, 2), ("green", 3, 1), ("blue", 2, 0), ("orange", 2, 0))
PILLAR_RGBA = (0.35, 0.35, 0.38, 1.0)


@dataclass
class Stockpile:
    """A scene with its bricks: body id -> colour name, and their layer (0 on the ground)."""

    scene: BrickScene
    colours: dict[int, str] = field(default_factory=dict)
    layers: dict[int, int] = field(default_factory=dict)
    centre: npt.NDArray[np.float64] = field(default_factory=lambda: np.zeros(3))

    def close(self) -> None:
        self.scene.close()


def row_offsets(rows: tuple[tuple[str, int, int], ...] = DEFAULT_ROWS) -> list[float]:
    """Where each row's centre lies from the pile's centre, in metres across the bricks' long
    axes (the direction the rows follow one another in)."""
    widths = [n * (_core.Brick.mbzirc(colour).width + TOUCH_GAP) for colour, n, _ in rows]
    offset = -(sum(widths) + ROW_GAP * (len(rows) - 1)) / 2
    centres = []
    for width in widths:
        centres.append(offset + width / 2)
        offset += width + ROW_GAP
    return centres


def stockpile_scene(seed: int = 0, rows: tuple[tuple[str, int, int], ...] = DEFAULT_ROWS,
                    origin: tuple[float, float] = (2.5, 0.0), yaw: float = 0.0, jitter: float = 0.004,
                    renderer: str = "auto", plate: float = 0.0, scene: Optional[BrickScene] = None) -> Stockpile:
    """Rows of same-colour bricks side by side, long axes along ``yaw`` (world), the rows one
    after another across it, centred on ``origin``; ``jitter`` (m): the seeded offset of each
    brick along its length (and 0.05 degrees of yaw per millimetre of it). The bricks of a
    second layer lie on the first layer's bricks, from the row's first brick on. ``plate``:
    the share of each top face the white steel plate covers (0: none; the grasp trials use
    brickfit.sim.scene.PLATE_SHARE, so that the magnet can grip). ``scene``: a world to lay the
    pile in (default: a new one)."""
    for k, row in enumerate(rows):
        if len(row) != 3 or row[0] not in _core.COLOURS or not (0 <= row[2] <= row[1]) or row[1] < 1:
            raise ValueError(f"rows[{k}]: expected (colour, n >= 1, 0 <= on_top <= n), got {row!r}")
    rng = np.random.default_rng(seed)
    scene = scene if scene is not None else BrickScene(renderer=renderer)  # type: ignore[arg-type]
    pile = Stockpile(scene)
    c, s = np.cos(yaw), np.sin(yaw)
    along, across = np.array([c, s]), np.array([-s, c])
    for (colour, n, on_top), centre in zip(rows, row_offsets(rows)):
        brick = _core.Brick.mbzirc(colour)
        first = centre - n * (brick.width + TOUCH_GAP) / 2
        for layer, count in ((0, n), (1, on_top)):
            for i in range(count):
                w = first + (i + 0.5) * (brick.width + TOUCH_GAP)  # on top: over the first layer's i-th
                shift = float(rng.uniform(-jitter, jitter))
                xy = np.asarray(origin) + w * across + shift * along
                z = (layer + 0.5) * brick.height
                T = planar_transform(xy[0], xy[1], z, yaw + np.radians(0.05) * shift * 1000.0)
                body = scene.add_brick(brick, T, plate=plate)
                pile.colours[body] = colour
                pile.layers[body] = layer
    pile.centre = np.array([origin[0], origin[1], 0.1])
    return pile


@dataclass
class MultiSequence:
    """Rendered frames of a scene of many bricks, with the camera's poses."""

    scene: BrickScene
    camera: RgbdCamera
    colours: dict[int, str]
    T_world_cameras: list[npt.NDArray[np.float64]]
    fps: float = 30.0
    segmentation: bool = True  # render each body's pixels too (Frame.segmentation), for truth

    def __iter__(self) -> Iterator[Frame]:
        for k, T in enumerate(self.T_world_cameras):
            yield self.camera.render(self.scene, T, stamp=k / self.fps, segmentation=self.segmentation)

    def __len__(self) -> int:
        return len(self.T_world_cameras)

    def close(self) -> None:
        self.scene.close()


def stockpile_sequence(seed: int = 0, speed: float = 0.5, duration: float = 6.0, fps: float = 30.0,
                       standoff: float = 2.6, height: float = 0.9, intrinsics: Optional[_core.CameraIntrinsics] = None,
                       noise: Optional[KinectNoise] = KinectNoise(), renderer: str = "auto",
                       rows: tuple[tuple[str, int, int], ...] = DEFAULT_ROWS) -> MultiSequence:
    """A camera ``height`` m up driving at ``speed`` m/s along a line ``standoff`` m in front of
    a seeded stockpile, past it from one side to the other, turning to keep aiming at it (the
    pile's yaw and the line's start are seeded too)."""
    rng = np.random.default_rng([seed, 7])
    yaw = float(rng.uniform(-0.3, 0.3))
    pile = stockpile_scene(seed, rows=rows, origin=(standoff, 0.0), yaw=yaw, renderer=renderer)
    camera = RgbdCamera(intrinsics or _core.CameraIntrinsics(), noise=noise, seed=seed, renderer=renderer)  # type: ignore[arg-type]
    n = int(round(duration * fps))
    y0 = -speed * duration / 2 + float(rng.uniform(-0.2, 0.2))
    poses = []
    for k in range(n):
        eye = np.array([0.0, y0 + speed * k / fps, height])
        target = pile.centre + np.array([0.0, 0.4 * (eye[1] - pile.centre[1]), 0.0])
        poses.append(look_at(eye, target))
    return MultiSequence(pile.scene, camera, pile.colours, poses, fps)


def stockpile_approach_sequence(seed: int = 0, speed: float = 0.5, start: float = 4.5, end: float = 1.6,
                                fps: float = 30.0, height: float = 0.9,
                                intrinsics: Optional[_core.CameraIntrinsics] = None,
                                noise: Optional[KinectNoise] = KinectNoise(), renderer: str = "auto",
                                rows: tuple[tuple[str, int, int], ...] = DEFAULT_ROWS) -> MultiSequence:
    """A camera ``height`` m up driving at ``speed`` m/s towards a seeded stockpile, from
    ``start`` to ``end`` metres before its centre, aiming at it (the pile's yaw and the line's
    lateral offset are seeded)."""
    if not 0 < end < start or speed <= 0:
        raise ValueError(f"start, end, speed: expected 0 < end < start and speed > 0, got {start}, {end}, {speed}")
    rng = np.random.default_rng([seed, 8])
    yaw = float(rng.uniform(-0.3, 0.3))
    pile = stockpile_scene(seed, rows=rows, origin=(start, 0.0), yaw=yaw, renderer=renderer)
    camera = RgbdCamera(intrinsics or _core.CameraIntrinsics(), noise=noise, seed=seed, renderer=renderer)  # type: ignore[arg-type]
    lateral = float(rng.uniform(-0.3, 0.3))
    n = int(np.floor((start - end) / speed * fps)) + 1
    poses = [look_at(np.array([speed * k / fps, lateral, height]), pile.centre) for k in range(n)]
    return MultiSequence(pile.scene, camera, pile.colours, poses, fps)


def occlusion_sequence(seed: int = 0, colour: str = "red", hidden_s: float = 1.0, speed: float = 0.3,
                       fps: float = 30.0, intrinsics: Optional[_core.CameraIntrinsics] = None,
                       noise: Optional[KinectNoise] = KinectNoise(), renderer: str = "auto",
                       occluder: str = "pillar") -> MultiSequence:
    """A brick 2 m ahead, an occluder between it and the camera, and the camera moving
    sideways so that the occluder hides the brick for about ``hidden_s`` s; the brick is seen
    for a second before and after. ``occluder``: "pillar", a grey pillar as wide as the
    brick's silhouette plus the distance the line of sight sweeps in that time (the camera at
    ``speed`` m/s); or a colour, a stack of four bricks of it lying broadside (their length
    across the line of sight, the stack 0.8 m high: it hides what lies behind it), the camera's
    speed then set so that their length hides the brick for ``hidden_s``. The hidden brick is
    the first of the sequence's colours (then the stack's bricks, bottom up)."""
    if occluder != "pillar" and occluder not in _core.COLOURS:
        raise ValueError(f"occluder: expected 'pillar' or one of {_core.COLOURS}, got {occluder!r}")
    scene = BrickScene(renderer=renderer)  # type: ignore[arg-type]
    brick = _core.Brick.mbzirc(colour)
    body = scene.add_brick(brick, planar_transform(2.0, 0.0, brick.height / 2, np.pi / 2))
    colours = {body: colour}
    # The sight line from the camera (0, y, 0.7) to the brick (x_brick, 0) crosses the
    # occluder's plane (x = d_pillar) at y ratio: it sweeps at `ratio` times the camera's speed; the brick,
    # broadside, spans length d_pillar / x_brick there. Wholly hidden while that span is
    # within the occluder, partly while they overlap.
    d_pillar, x_brick = 1.0, 2.0
    ratio = 1.0 - d_pillar / x_brick
    span = brick.length * d_pillar / x_brick
    if occluder == "pillar":
        half = 0.5 * (span + hidden_s * speed * ratio)
        pillar = _core.Brick("pillar", 0.1, 2 * half, 1.6, 50.0, _core.Brick.mbzirc("red").hsv)  # grey: no window takes it
        scene.add_brick(pillar, planar_transform(d_pillar, 0.0, 0.8, 0.0), rgba=PILLAR_RGBA)
    else:
        cover = _core.Brick.mbzirc(occluder)
        half = cover.length / 2
        if not 2 * half > span:
            raise ValueError(f"occluder: a {occluder} brick ({cover.length} m) cannot hide a {colour} one at 2 m")
        speed = (2 * half - span) / (hidden_s * ratio)
        for layer in range(4):
            stacked = scene.add_brick(cover, planar_transform(d_pillar, 0.0, (layer + 0.5) * cover.height, np.pi / 2))
            colours[stacked] = occluder
    camera = RgbdCamera(intrinsics or _core.CameraIntrinsics(), noise=noise, seed=seed, renderer=renderer)  # type: ignore[arg-type]
    occluded_y = 2.0 * (half + span / 2) / ratio  # camera travel with any of it hidden
    travel = occluded_y + 2.0 * speed  # a second in full view before and after
    n = int(round(travel / speed * fps))
    poses = []
    for k in range(n):
        y = -travel / 2 + speed * k / fps
        poses.append(look_at(np.array([0.0, y, 0.7]), np.array([x_brick, 0.0, brick.height / 2])))
    return MultiSequence(scene, camera, colours, poses, fps)
