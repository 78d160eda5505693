"""The boundary between a strategy and the simulator.

The strategy holds a :class:`SimRobotInterface`: it reads a :class:`~brickfit.strategy.interface.Sensors`
snapshot and queues commands. The trial loop, on the other side, publishes each step's
snapshot and takes the queued commands to apply them. The interface holds plain data and the
arm's kinematic model (a pybullet client of its own with the robot's model only): no path
leads from it to the simulated world, the true robot or the truth.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Union

import numpy as np
import numpy.typing as npt

from brickfit.sim.kinematics import ArmKinematics
from brickfit.strategy.interface import Sensors


@dataclass(frozen=True)
class Drive:
    speed: float       # m/s
    turn_rate: float   # rad/s


@dataclass(frozen=True)
class ArmTarget:
    q: tuple[float, ...]  # rad


@dataclass(frozen=True)
class MagnetSwitch:
    on: bool


Command = Union[Drive, ArmTarget, MagnetSwitch]


class SimRobotInterface:
    """Implements :class:`brickfit.strategy.interface.RobotInterface` for the trial loop."""

    def __init__(self, kinematics: ArmKinematics) -> None:
        self.kinematics = kinematics
        self._sensors: Optional[Sensors] = None
        self._commands: list[Command] = []
        self.commands_sent = 0  # every command ever queued (the guards' purity check reads it)

    # --- the strategy's side -----------------------------------------------------------------
    def read(self) -> Sensors:
        if self._sensors is None:
            raise RuntimeError("read: no sensor snapshot published yet")
        return self._sensors

    def _queue(self, command: Command) -> None:
        self.commands_sent += 1
        self._commands.append(command)

    def drive(self, speed: float, turn_rate: float) -> None:
        self._queue(Drive(float(speed), float(turn_rate)))

    def set_arm(self, q: npt.ArrayLike) -> None:
        q = np.asarray(q, dtype=np.float64).reshape(-1)
        if q.shape != (6,) or not np.all(np.isfinite(q)):
            raise ValueError(f"q: expected 6 finite joint angles (rad), got {q!r}")
        self._queue(ArmTarget(tuple(float(v) for v in q)))

    def set_magnet(self, on: bool) -> None:
        self._queue(MagnetSwitch(bool(on)))

    # --- the simulator's side ----------------------------------------------------------------
    def publish(self, sensors: Sensors) -> None:
        self._sensors = sensors

    def take_commands(self) -> list[Command]:
        commands, self._commands = self._commands, []
        return commands
