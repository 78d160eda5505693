"""Grasp strategies modelled as Petri nets (thesis sec. 4, Figs. 11 and 18).

Present so far: the Petri net engine (:mod:`brickfit.strategy.petri`) and the two nets'
structure (:mod:`brickfit.strategy.nets`). The simulated robot that runs them (the ATRV,
the arm, the magnet, the trial runner) is not written yet: see the README.
"""

from brickfit.strategy.petri import Firing, PetriNet, Transition

__all__ = ["Firing", "PetriNet", "Transition"]
