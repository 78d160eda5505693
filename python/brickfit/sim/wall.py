"""The MBZIRC 2020 wall (docs/wall.md): its L-shaped base in the simulator, the pattern of
bricks to lay on it (data: per layer, the sequence of colours), and the slot each brick of the
pattern goes to.

The base is two segments, each 4 m long, 0.4 m wide and 3 mm thick, meeting at a corner: the
**rgb segment** takes, per layer, a sequence of red, green and blue bricks (MBZIRC's rule: a
random order of 4 red, 2 green and 1 blue, 3.6 m of bricks end to end); the **orange segment**
takes the orange bricks (2 per layer). The **base frame**: its origin at the outer corner on the
ground, x along the rgb segment, y along the orange segment, z up; the rgb segment covers
x in [0, 4], y in [0, 0.4], the orange one x in [0, 0.4], y in [0.4, 4.4].

Only the arena and the pattern are here: the robot's carry and place, the perception of the
base and the wall, the Petri net and ``brickfit wall`` are not built yet (README).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Union

import numpy as np
import numpy.typing as npt
import pybullet

from brickfit import _core
from brickfit.geometry import as_transform, planar_transform
from brickfit.sim.scene import BrickScene, pybullet_from_transform

SEGMENT_LENGTH = 4.0      # m
SEGMENT_WIDTH = 0.4       # m
BASE_THICKNESS = 0.003    # m
# A purple that none of the four bricks' HSV windows takes (tests/test_wall.py checks it).
BASE_RGBA = (0.45, 0.20, 0.60, 1.0)
RGB_COLOURS = ("red", "green", "blue")
MBZIRC_LAYER = ("red",) * 4 + ("green",) * 2 + ("blue",)  # one layer of the rgb segment
MBZIRC_ORANGE_PER_LAYER = 2
MBZIRC_LAYERS = 5


@dataclass(frozen=True)
class WallPattern:
    """What to build: ``layers[k]``, the colours of layer k of the rgb segment in laying order
    from the corner; ``orange[k]``, how many orange bricks layer k of the orange segment takes.
    Both have one entry per layer."""

    layers: tuple[tuple[str, ...], ...]
    orange: tuple[int, ...]

    def __post_init__(self) -> None:
        try:
            data = {"layers": [list(layer) for layer in self.layers], "orange": list(self.orange)}
        except TypeError:
            raise ValueError(f"pattern: expected layers as sequences of colours and orange as a sequence of counts, "
                             f"got {self.layers!r}, {self.orange!r}") from None
        validate_pattern(data, "pattern")

    @property
    def bricks_requested(self) -> int:
        return sum(len(layer) for layer in self.layers) + sum(self.orange)

    def to_json(self) -> dict[str, Any]:
        return {"layers": [list(layer) for layer in self.layers], "orange": list(self.orange)}


def validate_pattern(data: Any, source: str) -> None:
    """A ValueError naming ``source`` and the field unless ``data`` is a pattern: ``{"layers":
    [[colour, ...], ...], "orange": [count, ...]}``, one entry per layer in each, at least one
    layer, the rgb segment's colours red, green or blue, each layer's bricks end to end no longer
    than a segment, and as many orange bricks as fit one."""
    if not isinstance(data, dict):
        raise ValueError(f"{source}: expected an object with 'layers' and 'orange', got {type(data).__name__}")
    unknown = sorted(set(data) - {"layers", "orange"})
    if unknown:
        raise ValueError(f"{source}: unexpected field(s) {unknown}; expected 'layers' and 'orange'")
    layers, orange = data.get("layers"), data.get("orange")
    if not isinstance(layers, list) or not layers:
        raise ValueError(f"{source}.layers: expected a non-empty list of layers (lists of colours), got {layers!r}")
    if not isinstance(orange, list) or len(orange) != len(layers):
        raise ValueError(f"{source}.orange: expected a list of {len(layers)} counts (one per layer), got {orange!r}")
    for k, layer in enumerate(layers):
        if not isinstance(layer, list) or not layer:
            raise ValueError(f"{source}.layers[{k}]: expected a non-empty list of colours, got {layer!r}")
        for i, colour in enumerate(layer):
            if colour not in RGB_COLOURS:
                raise ValueError(f"{source}.layers[{k}][{i}]: expected one of {list(RGB_COLOURS)} (orange bricks go "
                                 f"to the orange segment: 'orange'), got {colour!r}")
        length = sum(_core.Brick.mbzirc(c).length for c in layer)
        if length > SEGMENT_LENGTH + 1e-9:
            raise ValueError(f"{source}.layers[{k}]: expected bricks no longer than the {SEGMENT_LENGTH} m segment "
                             f"end to end, got {length:.2f} m")
    fit = int(SEGMENT_LENGTH // _core.Brick.mbzirc("orange").length)
    for k, n in enumerate(orange):
        if not isinstance(n, (int, np.integer)) or isinstance(n, bool) or not 0 <= n <= fit:
            raise ValueError(f"{source}.orange[{k}]: expected a whole number of orange bricks from 0 to {fit}, "
                             f"got {n!r}")


def mbzirc_pattern(seed: int = 0, layers: int = MBZIRC_LAYERS) -> WallPattern:
    """MBZIRC's rule, seeded: each layer of the rgb segment a random order of 4 red, 2 green and
    1 blue, the orange segment 2 orange bricks a layer (5 layers: 45 bricks)."""
    if not isinstance(layers, int) or isinstance(layers, bool) or not 1 <= layers <= 20:
        raise ValueError(f"layers: expected a whole number from 1 to 20, got {layers!r}")
    rng = np.random.default_rng([seed, 12])
    rows = tuple(tuple(str(c) for c in rng.permutation(MBZIRC_LAYER)) for _ in range(layers))
    return WallPattern(rows, (MBZIRC_ORANGE_PER_LAYER,) * layers)


def load_pattern(path: Union[str, Path]) -> WallPattern:
    """The pattern in a JSON file (:func:`validate_pattern`'s format); errors name the file."""
    p = Path(path)
    try:
        data = json.loads(p.read_text())
    except OSError as e:
        raise ValueError(f"pattern file {str(p)!r}: cannot read it ({e.strerror})") from None
    except json.JSONDecodeError as e:
        raise ValueError(f"pattern file {str(p)!r}: not JSON ({e.msg}, line {e.lineno})") from None
    validate_pattern(data, f"pattern file {str(p)!r}")
    return WallPattern(tuple(tuple(layer) for layer in data["layers"]), tuple(data["orange"]))


@dataclass(frozen=True)
class Slot:
    """Where one brick of the pattern goes: ``T_base_brick`` (base frame; the brick's x along
    its segment)."""

    layer: int
    index: int          # its place in the layer's sequence, from the corner
    colour: str
    segment: str        # "rgb" | "orange"
    T_base_brick: npt.NDArray[np.float64]


def slots(pattern: WallPattern, gap: float = 0.0) -> list[Slot]:
    """Every brick's slot, layer by layer (the rgb segment's then the orange one's): the bricks
    of a layer end to end along the middle of their segment, ``gap`` metres apart (0: touching),
    the sequence centred on it, each layer on the one below."""
    if not 0.0 <= gap <= 0.05:
        raise ValueError(f"gap: expected 0 to 0.05 m between the bricks of a layer, got {gap!r}")
    out = []
    for k, layer in enumerate(pattern.layers):
        lengths = [_core.Brick.mbzirc(c).length for c in layer]
        span = sum(lengths) + gap * (len(lengths) - 1)
        if span > SEGMENT_LENGTH + 1e-9:
            raise ValueError(f"gap: layer {k}'s bricks {gap} m apart need {span:.2f} m, more than the segment's "
                             f"{SEGMENT_LENGTH} m")
        x = (SEGMENT_LENGTH - span) / 2
        for i, (colour, length) in enumerate(zip(layer, lengths)):
            z = BASE_THICKNESS + (k + 0.5) * _core.Brick.mbzirc(colour).height
            out.append(Slot(k, i, colour, "rgb", planar_transform(x + length / 2, SEGMENT_WIDTH / 2, z, 0.0)))
            x += length + gap
    orange = _core.Brick.mbzirc("orange")
    for k, n in enumerate(pattern.orange):
        y = SEGMENT_WIDTH + (SEGMENT_LENGTH - n * orange.length) / 2
        for i in range(n):
            z = BASE_THICKNESS + (k + 0.5) * orange.height
            out.append(Slot(k, i, "orange", "orange",
                            planar_transform(SEGMENT_WIDTH / 2, y + (i + 0.5) * orange.length, z, np.pi / 2)))
    return out


def add_wall_base(scene: BrickScene, T_world_base: npt.ArrayLike) -> list[int]:
    """The two segments of the base as static boxes in ``scene``, the base frame at
    ``T_world_base`` (its z along the world's up: a pose on the ground), the ground not drawn
    under them (``scene.ground`` replaced: BrickScene.cut_ground). Returns their body ids
    (rgb segment, orange segment)."""
    if not isinstance(scene, BrickScene):
        raise TypeError(f"scene: expected a BrickScene, got {type(scene).__name__}")
    T_world_base = as_transform(T_world_base, "T_world_base")
    if abs(T_world_base[2, 2] - 1.0) > 1e-6 or abs(T_world_base[2, 3]) > 1e-6:
        raise ValueError("T_world_base: expected a pose on the ground (z up, origin at z = 0), "
                         f"got z axis {T_world_base[:3, 2].round(3).tolist()} at height {T_world_base[2, 3]:.3f} m")
    bodies = []
    h = BASE_THICKNESS / 2
    for centre, half in (((SEGMENT_LENGTH / 2, SEGMENT_WIDTH / 2, h), (SEGMENT_LENGTH / 2, SEGMENT_WIDTH / 2, h)),
                         ((SEGMENT_WIDTH / 2, SEGMENT_WIDTH + SEGMENT_LENGTH / 2, h),
                          (SEGMENT_WIDTH / 2, SEGMENT_LENGTH / 2, h))):
        col = pybullet.createCollisionShape(pybullet.GEOM_BOX, halfExtents=half, physicsClientId=scene.client)
        vis = pybullet.createVisualShape(pybullet.GEOM_BOX, halfExtents=half, rgbaColor=BASE_RGBA,
                                         physicsClientId=scene.client)
        position, orientation = pybullet_from_transform(T_world_base @ planar_transform(*centre, 0.0))
        bodies.append(pybullet.createMultiBody(0.0, col, vis, position, orientation, physicsClientId=scene.client))
    # the ground is not drawn under the 3 mm plate: the EGL renderer z-fights the two (BrickScene.cut_ground)
    scene.cut_ground(T_world_base, [(0.0, SEGMENT_LENGTH, 0.0, SEGMENT_WIDTH),
                                    (0.0, SEGMENT_WIDTH, SEGMENT_WIDTH, SEGMENT_WIDTH + SEGMENT_LENGTH)])
    return bodies
