"""The two grasp strategies' nets: the thesis's (sec. 4, Fig. 11) and the improved one of its
future work (sec. 6.1, Fig. 18). Guards and actions are passed in by name, so the same
structure runs against the simulator or is checked on its own (``PetriNet.violations``).

Stage places (one token moves through them): ``search`` (drive towards the prior location,
looking), ``track`` (brick found: estimate while driving, updating the base's goal), ``settle``
(paper only: base stopped until the estimate converges), ``reach`` (move in while the arm
stretches to the grasp pose), ``grip`` (magnet on), ``lift``, then ``done`` or ``failed``.
Resource places of the paper net: ``base_moving`` / ``base_stopped`` and ``estimating`` /
``not_estimating``: the thesis stops estimating before it reaches.
"""

from __future__ import annotations

from typing import Any, Callable, Mapping, Optional

from brickfit.strategy.petri import PetriNet, Transition

Hook = Callable[[Any], Any]
STAGES_PAPER = ("search", "track", "settle", "reach", "grip", "lift")
STAGES_NONSTOP = ("search", "track", "reach", "grip", "lift")


def _never(_: Any) -> bool:
    return False


def _t(name: str, inputs: dict, outputs: dict, guards: Mapping[str, Hook], actions: Mapping[str, Hook],
       label: str = "") -> Transition:
    # A condition the caller does not provide never holds (the structure alone stays checkable).
    return Transition(name, inputs, outputs, guards.get(name, _never), actions.get(name), label)


def _timeouts(stages: tuple[str, ...], guards, actions, extra: Optional[dict[str, dict]] = None) -> list[Transition]:
    extra = extra or {}
    return [_t(f"timeout_{s}", {s: 1, **extra.get(s, {})}, {"failed": 1}, guards, actions, "trial time out")
            for s in stages]


def paper_net(guards: Mapping[str, Hook] = {}, actions: Mapping[str, Hook] = {}) -> PetriNet:  # noqa: B006
    """The thesis's strategy (Fig. 11): found, approach while estimating, stop until the
    estimate converges, then stop estimating and reach with a pre-set arm configuration."""
    g, a = guards, actions
    transitions = [
        _t("found", {"search": 1}, {"track": 1}, g, a, "valid estimate"),
        _t("lost_tracking", {"track": 1}, {"search": 1}, g, a, "lost too long"),
        _t("close", {"track": 1, "base_moving": 1}, {"settle": 1, "base_stopped": 1}, g, a, "within stop distance"),
        _t("converged", {"settle": 1, "base_stopped": 1, "estimating": 1},
           {"reach": 1, "base_moving": 1, "not_estimating": 1}, g, a, "estimate converged"),
        _t("lost_settling", {"settle": 1, "base_stopped": 1}, {"search": 1, "base_moving": 1}, g, a, "lost too long"),
        _t("at_grasp_pose", {"reach": 1}, {"grip": 1}, g, a, "arm at grasp pose"),
        _t("attached", {"grip": 1}, {"lift": 1}, g, a, "magnet holds"),
        _t("lifted", {"lift": 1}, {"done": 1}, g, a, "10 cm up for 1 s"),
        *_timeouts(STAGES_PAPER, g, a, {"settle": {"base_stopped": 1}}),
    ]
    return PetriNet("paper", {"search": 1, "base_moving": 1, "estimating": 1}, transitions,
                    forbidden=[{"reach": 1, "estimating": 1},   # the thesis stops estimating first
                               {"settle": 1, "base_moving": 1},  # ... and the base while settling
                               {"done": 1, "failed": 1}])


def nonstop_net(guards: Mapping[str, Hook] = {}, actions: Mapping[str, Hook] = {}) -> PetriNet:  # noqa: B006
    """The improved strategy (Fig. 18): the camera keeps the brick centred, the grasp pose is
    computed at run time from the estimate, and the base does not stop."""
    g, a = guards, actions
    transitions = [
        _t("found", {"search": 1}, {"track": 1}, g, a, "valid estimate"),
        _t("lost_tracking", {"track": 1}, {"search": 1}, g, a, "lost too long"),
        _t("in_reach", {"track": 1}, {"reach": 1}, g, a, "within reach, estimate good"),
        _t("lost_reaching", {"reach": 1}, {"search": 1}, g, a, "lost too long"),
        _t("at_grasp_pose", {"reach": 1}, {"grip": 1}, g, a, "arm at grasp pose"),
        _t("attached", {"grip": 1}, {"lift": 1}, g, a, "magnet holds"),
        _t("lifted", {"lift": 1}, {"done": 1}, g, a, "10 cm up for 1 s"),
        *_timeouts(STAGES_NONSTOP, g, a),
    ]
    return PetriNet("nonstop", {"search": 1}, transitions, forbidden=[{"done": 1, "failed": 1}])
