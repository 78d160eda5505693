"""Scoring a trial against the simulator's truth (the strategy never sees any of it)."""

from __future__ import annotations

from typing import Optional

import numpy as np

import brickfit

LIFT_HEIGHT = 0.10   # m above the brick's resting height ...
LIFT_HOLD = 1.0      # s ... held this long: a successful pick
STOPPED_SPEED = 0.02  # m/s


class Score:
    """Follows the truth step by step: when the magnet first held the brick, where on the
    plate, when the brick was lifted, how long the base stood still before that."""

    def __init__(self, brick: brickfit.Brick) -> None:
        self.brick = brick
        self.time_to_attach: Optional[float] = None     # the last attach (after any retries)
        self.first_attach: Optional[float] = None
        self.offset: Optional[np.ndarray] = None        # magnet - plate centre, brick frame, at the last attach
        self.up_since: Optional[float] = None           # brick held >= LIFT_HEIGHT up since
        self.stopped_s = 0.0
        self._was_held = False

    def update(self, now: float, dt: float, held: bool, T_world_brick: np.ndarray, T_world_magnet: np.ndarray,
               base_speed: float, rest_z: Optional[float] = None) -> None:
        """One step of the truth. ``rest_z``: the height (m, world) the scored brick's centre
        rested at (default: on the ground, half its height; a brick of a pile's second layer
        rests higher, and is up only LIFT_HEIGHT above that)."""
        if self.up_since is None and base_speed < STOPPED_SPEED:
            self.stopped_s += dt
        if held and not self._was_held:
            self.time_to_attach = now
            self.first_attach = now if self.first_attach is None else self.first_attach
            p = np.linalg.inv(T_world_brick) @ np.append(T_world_magnet[:3, 3], 1.0)
            self.offset = p[:3] - [0.0, 0.0, self.brick.height / 2]
        self._was_held = held
        rest = self.brick.height / 2 if rest_z is None else rest_z
        up = held and T_world_brick[2, 3] >= rest + LIFT_HEIGHT
        if not up:
            self.up_since = None
        elif self.up_since is None:
            self.up_since = now

    def success(self, now: float) -> bool:
        """Held, 10 cm up, for at least a second, at the end of the trial."""
        return self.up_since is not None and now - self.up_since >= LIFT_HOLD - 1e-9
