"""The arena of a wall build (docs/wall.md): the wall's L-shaped base, one stockpile per colour
of the pattern, the robot between them, all seeded; and the map the strategy is given.

World frame: the robot starts at the origin facing +x. The piles lie ahead of it, ``distance``
metres from the base's near edge, broadside to the robot (the bricks' long axes along world y,
each pile's bricks side by side along x, a second layer on the nearest ones); the base lies
behind it, its rgb segment along world y with its near edge at world x = -(distance - PILE_X),
the orange segment going away from the robot (world -x). The map the strategy is given is the
truth moved by a seeded error (``map_error``: metres and radians), as a surveyed arena would
be; the odometry frame is the world at the start.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional

import numpy as np
import numpy.typing as npt

from brickfit import _core
from brickfit.geometry import planar_transform
from brickfit.sim.scene import PLATE_SHARE, BrickScene
from brickfit.sim.stockpile import Stockpile, stockpile_scene
from brickfit.sim.wall import SEGMENT_LENGTH, Slot, WallPattern, add_wall_base, slots
from brickfit.strategy.wall_policy import BrickJob

# m between the bricks of a layer: a brick placed within 1.5 cm of its slot does not land on
# its neighbour's end (touching slots did: a brick 2 cm off tipped the one before it)
SLOT_GAP = 0.03
PILE_X = 2.8          # m: the near face of the piles' nearest bricks, ahead of the robot's start
PILE_Y = {"red": -1.3, "green": 0.0, "blue": 1.6, "orange": 3.4}  # m: each pile's centre across


def pile_rows(colour: str, needed: int) -> tuple[str, int, int]:
    """A pile for ``needed`` bricks and one spare: the first layer one more than half of them,
    the rest on top (long bricks, blue and orange, in one layer)."""
    total = needed + 1
    if colour in ("blue", "orange"):
        return (colour, total, 0)
    first = total // 2 + 1
    return (colour, first, min(first, total - first))


@dataclass
class Arena:
    """The world of one build. ``T_world_wall``: the base frame (brickfit.sim.wall);
    ``T_map_wall`` / ``pile_xy_map``: what the strategy is told; ``piles``: colour -> pile."""

    scene: BrickScene
    pattern: WallPattern
    slots: list[Slot]
    T_world_wall: npt.NDArray[np.float64]
    T_map_wall: npt.NDArray[np.float64]
    pile_xy_map: dict[str, tuple[float, float]]
    piles: dict[str, Stockpile] = field(default_factory=dict)
    base_bodies: list[int] = field(default_factory=list)

    @property
    def colours(self) -> dict[int, str]:
        return {b: c for p in self.piles.values() for b, c in p.colours.items()}

    def jobs(self) -> list[BrickJob]:
        """The slots in laying order (layer by layer, from the corner), as the strategy's jobs."""
        return [BrickJob(s.colour, s.T_base_brick, f"layer {s.layer} brick {s.index} ({s.colour})") for s in self.slots]


def build_arena(scene: BrickScene, pattern: WallPattern, seed: int, distance: float = 5.0,
                map_error: tuple[float, float] = (0.05, np.radians(2.0))) -> Arena:
    """Lays the base and the piles in ``scene`` for ``pattern`` (only its rgb segment's bricks:
    orange is not built, docs/wall.md) and returns the arena with its map."""
    if pattern.orange and any(pattern.orange):
        raise ValueError(f"pattern.orange: expected no orange bricks (the orange segment is not built), "
                         f"got {list(pattern.orange)}")
    if not 2.0 <= distance <= 10.0:
        raise ValueError(f"distance: expected 2 to 10 m between the piles and the wall, got {distance}")
    rng = np.random.default_rng([seed, 31])
    wall_x = PILE_X - distance
    # the base frame: x along world +y (the rgb segment), y along world -x (away from the robot)
    T_world_wall = planar_transform(wall_x + float(rng.uniform(-0.05, 0.05)),
                                    -SEGMENT_LENGTH / 2 + float(rng.uniform(-0.1, 0.1)), 0.0,
                                    np.pi / 2 + float(rng.uniform(-np.radians(3), np.radians(3))))
    bodies = add_wall_base(scene, T_world_wall)
    needed: dict[str, int] = {}
    for layer in pattern.layers:
        for c in layer:
            needed[c] = needed.get(c, 0) + 1
    piles, pile_xy = {}, {}
    for colour, n in needed.items():
        rows = (pile_rows(colour, n),)
        width = _core.Brick.mbzirc(colour).width
        centre_x = PILE_X + rows[0][1] * width / 2 + float(rng.uniform(-0.05, 0.05))
        centre_y = PILE_Y[colour] + float(rng.uniform(-0.1, 0.1))
        yaw = -np.pi / 2 + float(rng.uniform(-np.radians(5), np.radians(5)))
        piles[colour] = stockpile_scene(int(rng.integers(2**31)), rows, (centre_x, centre_y), yaw,
                                        plate=PLATE_SHARE, scene=scene)
        pile_xy[colour] = (PILE_X + width / 2, PILE_Y[colour])  # the map: its nearest brick, nominally
    dx, dy = rng.uniform(-map_error[0], map_error[0], 2)
    T_map_world = planar_transform(float(dx), float(dy), 0.0, float(rng.uniform(-map_error[1], map_error[1])))
    T_map_wall = T_map_world @ T_world_wall
    pile_map = {c: tuple((T_map_world @ np.array([x, y, 0.0, 1.0]))[:2].tolist()) for c, (x, y) in pile_xy.items()}
    return Arena(scene, pattern, slots(pattern, SLOT_GAP), T_world_wall, T_map_wall, pile_map, piles, bodies)  # type: ignore[arg-type]


def slot_in_world(arena: Arena, slot: Slot) -> npt.NDArray[np.float64]:
    return arena.T_world_wall @ slot.T_base_brick


def nearest_slot(arena: Arena, T_world_brick: npt.ArrayLike) -> Optional[int]:
    """The index of the slot whose centre is nearest the brick's (None without slots)."""
    if not arena.slots:
        return None
    p = np.asarray(T_world_brick)[:3, 3]
    return int(np.argmin([np.linalg.norm(slot_in_world(arena, s)[:3, 3] - p) for s in arena.slots]))
