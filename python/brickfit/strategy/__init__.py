"""Grasp strategies modelled as Petri nets (thesis sec. 4, Figs. 11 and 18).

- :mod:`~brickfit.strategy.petri`: the Petri net engine (guards, actions, log, reachability,
  forbidden markings, pictures);
- :mod:`~brickfit.strategy.nets`: the two nets' structure;
- :mod:`~brickfit.strategy.paper` and :mod:`~brickfit.strategy.nonstop`: one policy per net
  (guards, actions, stage activities), sharing :mod:`~brickfit.strategy.grasp`;
- :mod:`~brickfit.strategy.controller`: motion primitives; :mod:`~brickfit.strategy.perception`:
  the tracker as the strategy uses it (:mod:`~brickfit.strategy.pile_perception`: one brick
  chosen out of a stockpile, with the multi-brick tracker); :mod:`~brickfit.strategy.interface`: what the strategy
  may know of the robot (no path to the world).

The simulator that runs them is :mod:`brickfit.trials`.
"""

from __future__ import annotations

from typing import Optional

import numpy.typing as npt

import brickfit
from brickfit.strategy.config import StrategyConfig
from brickfit.strategy.grasp import GraspPolicy
from brickfit.strategy.interface import CameraFrame, Kinematics, RobotInterface, Sensors
from brickfit.strategy.nets import STRATEGIES
from brickfit.strategy.nonstop import NonstopPolicy
from brickfit.strategy.paper import PaperPolicy
from brickfit.strategy.perception import BrickEstimator
from brickfit.strategy.petri import Firing, PetriNet, Transition
from brickfit.strategy.pile_perception import PileEstimator

SCENES: tuple[str, ...] = ("single", "stockpile")


def make_strategy(strategy: str, robot: RobotInterface, brick: brickfit.Brick, prior_xy: npt.ArrayLike,
                  camera: brickfit.CameraIntrinsics, config: Optional[StrategyConfig] = None,
                  check_guards: bool = False, scene: str = "single") -> GraspPolicy:
    """The policy of ``strategy`` (``"paper"``: thesis Fig. 11; ``"nonstop"``: Fig. 18).
    ``scene``: ``"single"``, one brick of its colour in view (the thesis's tracker), or
    ``"stockpile"``, the nearest free brick of the colour in a pile (the multi-brick tracker,
    :class:`~brickfit.strategy.pile_perception.PileEstimator`)."""
    if strategy not in STRATEGIES:
        raise ValueError(f"strategy: expected one of {STRATEGIES}, got {strategy!r}")
    if scene not in SCENES:
        raise ValueError(f"scene: expected one of {SCENES}, got {scene!r}")
    cls = PaperPolicy if strategy == "paper" else NonstopPolicy
    return cls(robot, brick, prior_xy, camera, config, check_guards,
               PileEstimator if scene == "stockpile" else BrickEstimator)


__all__ = ["SCENES", "STRATEGIES", "BrickEstimator", "PileEstimator", "CameraFrame", "Firing", "GraspPolicy", "Kinematics", "NonstopPolicy", "PaperPolicy",
           "PetriNet", "RobotInterface", "Sensors", "StrategyConfig", "Transition", "make_strategy"]
