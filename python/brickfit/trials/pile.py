"""A grasp trial's stockpile and its truth: where the pile lies, which brick the robot should
take (the nearest free one of the target's colour), which it took, and whether it disturbed
the others (the strategy never sees any of it)."""

from __future__ import annotations

from typing import Any, Optional

import numpy as np
import numpy.typing as npt

import brickfit
from brickfit.sim.scene import PLATE_SHARE, BrickScene
from brickfit.sim.stockpile import DEFAULT_ROWS, row_offsets, stockpile_scene
from brickfit.strategy.pile_perception import lies_on, preferred
from brickfit.trials.scenario import Scenario, TrialConfig

NEIGHBOUR_MOVED = 0.02  # m: a brick not taken that moved further has been disturbed (a failure)
# m/s: the lift out of a pile goes straight up at this speed (StrategyConfig.lift_speed), as
# with the stand-off below, when the trial is given no StrategyConfig of its own (one given is
# used as it is): the joint-space lift arcs the magnet back by ~5 cm and
# drags the brick, tilted, against its neighbours (measured: 4 of 14 bricks moved 3-4 cm).
PILE_LIFT_SPEED = 0.1
# m: the base stops this far from the target's centre (StrategyConfig.standoff; 0.72 for a
# lone brick): with 0.72 the front wheels, 0.42 m ahead of the base's centre and 0.33 m aside,
# ran into the target's neighbours when the robot came at the row obliquely.
PILE_STANDOFF = 0.9
# The base comes in along the target's length axis (StrategyConfig.align) when a neighbouring
# row's near end stands within ALIGN_CLEARANCE of the base's front at the stand-off (the rows
# are centred on one line, so a longer row's near end stands nearer the robot): straight at a
# green target from 23-28 degrees off its axis, a front wheel pushed the blue row's near end
# 4-16 cm (green seeds 34, 46, 89). Red's green neighbours leave 0.18 m: red comes straight.
FRONT = 0.42            # m, the front wheels' reach ahead of the base's centre
ALIGN_CLEARANCE = 0.1   # m


def pile_standoff(brick: brickfit.Brick) -> float:
    """PILE_STANDOFF, and for a brick longer than a red one its extra half length more: the
    target's near end, and its neighbours' beside it, come that much closer to the base
    (green: 1.05 m)."""
    return max(PILE_STANDOFF, PILE_STANDOFF + (brick.length - 0.3) / 2)


def pile_align(colour: str, rows: tuple[tuple[str, int, int], ...] = DEFAULT_ROWS) -> bool:
    """Whether the base comes in along a ``colour`` target's axis (StrategyConfig.align): at
    the stand-off (:func:`pile_standoff`) its front would stand less than ALIGN_CLEARANCE
    beyond the near end of the longest brick of its row or the rows beside it."""
    names = [r[0] for r in rows]
    k = names.index(colour)
    beside = [names[j] for j in (k - 1, k, k + 1) if 0 <= j < len(names)]
    longest = max(brickfit.Brick.mbzirc(c).length for c in beside)
    return pile_standoff(brickfit.Brick.mbzirc(colour)) - FRONT - longest / 2 < ALIGN_CLEARANCE


class PileTruth:
    """The default stockpile (brickfit.sim.stockpile.DEFAULT_ROWS, plates on every brick) laid
    so that the row of ``cfg.colour`` has its centre at the scenario's (distance, lateral) and
    the bricks the scenario's yaw; the jitter of the bricks is seeded by the scenario's stream."""

    def __init__(self, scene: BrickScene, scenario: Scenario, cfg: TrialConfig) -> None:
        rows = DEFAULT_ROWS
        names = [r[0] for r in rows]
        if cfg.colour not in names:
            raise ValueError(f"colour: expected a colour of the stockpile's rows {names}, got {cfg.colour!r}")
        offset = row_offsets(rows)[names.index(cfg.colour)]
        across = np.array([-np.sin(scenario.yaw), np.cos(scenario.yaw)])
        origin = np.array([scenario.distance, scenario.lateral]) - offset * across
        self.colour = cfg.colour
        self.brick = brickfit.Brick.mbzirc(cfg.colour)
        self.scene = scene
        self.pile = stockpile_scene(scenario.seeds["scenario"], rows, (float(origin[0]), float(origin[1])),
                                    scenario.yaw, plate=PLATE_SHARE, scene=scene)
        self.start = {b: scene.T_world_brick(b) for b in self.pile.colours}

    def free(self) -> list[int]:
        """The bricks of the target's colour that no brick lies on (at the start)."""
        return [b for b, c in self.pile.colours.items() if c == self.colour and not any(
            o != b and lies_on(self.start[o], self.start[b], self.brick) for o in self.pile.colours)]

    def intended(self, xy: npt.ArrayLike) -> int:
        """The brick the strategy's rule takes, by the truth, from ``xy`` (world, m): of the
        free bricks of the target's colour, the top layer's nearest
        (brickfit.strategy.pile_perception.preferred)."""
        free = self.free()
        return free[preferred([self.start[b] for b in free], xy, self.brick)]

    def named(self, T_odom_brick: Optional[npt.NDArray[np.float64]],
              T_world_odom: npt.NDArray[np.float64]) -> Optional[dict[str, Any]]:
        """The brick the strategy names when it commits to a grasp (its descent starts): of the
        pile's bricks at the start, the one whose centre is nearest to the strategy's estimate
        ``T_odom_brick`` (mapped to the world by the truth's ``T_world_odom``). Returns its body
        id, colour and layer, and ``error_m``, how far the estimate lay from it (None without an
        estimate)."""
        if T_odom_brick is None:
            return None
        p = (T_world_odom @ T_odom_brick)[:3, 3]
        body, d = min(((b, float(np.linalg.norm(T[:3, 3] - p))) for b, T in self.start.items()), key=lambda x: x[1])
        return {"body": body, "colour": self.pile.colours[body], "layer": self.pile.layers[body], "error_m": d}

    def outcome(self, held: Optional[int], taken: Optional[int], robot_start_xy: npt.ArrayLike,
                named: Optional[dict[str, Any]] = None) -> dict[str, Any]:
        """What was taken and what moved. ``held``: the brick the magnet holds at the end;
        ``taken``: the last one it held at all (a dropped brick is taken, not held); ``named``:
        :meth:`named` at the last descent (None: never descended). ``picked``: the taken brick's
        colour and layer, whether it was free, whether it was the one named, whether it was the
        one the rule intends from where the robot started, and whether it was dropped (None when the
        magnet never held one); ``named``: the named brick's colour, layer and the estimate's
        error; ``neighbours_max_moved_m``: the furthest any other brick moved;
        ``neighbours_moved``: how many moved more than NEIGHBOUR_MOVED; ``disturbed``: those, by
        colour, layer and distance moved. The taken brick is no neighbour."""
        moved = {b: float(np.linalg.norm(self.scene.T_world_brick(b)[:3, 3] - T[:3, 3]))
                 for b, T in self.start.items() if b != taken}
        picked = None
        if taken is not None and taken in self.pile.colours:
            picked = {"colour": self.pile.colours[taken], "layer": self.pile.layers[taken],
                      "free": taken in self.free(), "intended": taken == self.intended(robot_start_xy),
                      "named": named is not None and taken == named["body"],
                      "dropped": held != taken}
        disturbed = [{"colour": self.pile.colours[b], "layer": self.pile.layers[b], "moved_m": m}
                     for b, m in moved.items() if m > NEIGHBOUR_MOVED]
        return {"picked": picked, "named": None if named is None else {k: v for k, v in named.items() if k != "body"},
                "neighbours_max_moved_m": max(moved.values(), default=0.0),
                "neighbours_moved": len(disturbed), "disturbed": disturbed}
