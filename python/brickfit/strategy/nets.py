"""The two grasp strategies' nets: the thesis's (sec. 4, Fig. 11) and the improved one of its
future work (sec. 6.1, Fig. 18), both with a checked lift and retries. Guards and actions are
passed in by name, so the same structure runs against the robot or is checked on its own
(``PetriNet.violations``).

Stage places (one token moves through them): ``search`` (drive towards where the brick should
be, looking), ``track`` (brick found: estimate while driving, updating the base's goal),
``settle`` (paper only: base stopped until the estimate converges), ``reach`` (move in while
the arm goes to the hover pose above the plate), ``descend`` (onto the plate once the base is
there), ``grip`` (the magnet is on: wait for its contact), ``lift`` (raise until the robot
senses the brick held up), ``retreat`` (a failed grip or lift: magnet off, arm back to look),
then ``done`` or ``failed``.

Retries are counted by the net itself: ``retries_left`` starts with ``max_attempts - 1``
tokens; a failed grip or lift moves one to ``retries_used``; with none left the net gives up
(``give_up_grip`` / ``give_up_lift``, into ``failed``). The paper net's resource places
``base_moving`` / ``base_stopped`` and ``estimating`` / ``not_estimating`` say that the
thesis stops the base to settle and stops estimating before it reaches.
"""

from __future__ import annotations

from typing import Any, Callable, Mapping, Optional

from brickfit.strategy.petri import PetriNet, Transition

Hook = Callable[[Any], Any]
STAGES_PAPER = ("search", "track", "settle", "reach", "descend", "grip", "lift", "retreat")
STAGES_NONSTOP = ("search", "track", "reach", "descend", "grip", "lift", "retreat")
STAGES = ("search", "track", "settle", "reach", "descend", "grip", "lift", "retreat", "done", "failed")
STRATEGIES = ("paper", "nonstop")


def _never(_: Any) -> bool:
    return False


def _t(name: str, inputs: dict, outputs: dict, guards: Mapping[str, Hook], actions: Mapping[str, Hook],
       label: str = "") -> Transition:
    # A condition the caller does not provide never holds (the structure alone stays checkable).
    return Transition(name, inputs, outputs, guards.get(name, _never), actions.get(name), label)


def _timeouts(stages: tuple[str, ...], guards, actions, extra: Optional[dict[str, dict]] = None) -> list[Transition]:
    extra = extra or {}
    return [_t(f"timeout_{s}", {s: 1, **extra.get(s, {})}, {"failed": 1, **extra.get(s, {})}, guards, actions,
               "trial time out") for s in stages]


def _grasp_part(g, a, max_attempts: int, retreat_in: dict, retreat_out: dict) -> list[Transition]:
    """Reach, descend, grip, lift, and the retries: shared by both nets."""
    retries = max_attempts - 1
    used = {"retries_used": retries} if retries else {}
    part = [
        _t("above_plate", {"reach": 1}, {"descend": 1}, g, a, "arm at the hover pose"),
        _t("at_grasp_pose", {"descend": 1}, {"grip": 1}, g, a, "arm on the plate: magnet on"),
        _t("attached", {"grip": 1}, {"lift": 1}, g, a, "magnet contact"),
        _t("lifted", {"lift": 1}, {"done": 1}, g, a, "contact kept, magnet 10 cm up for 1 s"),
        # Listed before the retries: with no retry left only these can fire.
        _t("give_up_grip", {"grip": 1, **used}, {"failed": 1, **used}, g, a, "no contact, no retry left"),
        _t("give_up_lift", {"lift": 1, **used}, {"failed": 1, **used}, g, a, "grip lost, no retry left"),
        _t("retreated", {"retreat": 1, **retreat_in}, {"search": 1, **retreat_out}, g, a, "arm back: look again"),
    ]
    if retries:
        part += [
            _t("grip_missed", {"grip": 1, "retries_left": 1}, {"retreat": 1, "retries_used": 1}, g, a,
               "no contact"),
            _t("lift_failed", {"lift": 1, "retries_left": 1}, {"retreat": 1, "retries_used": 1}, g, a,
               "grip lost or not up in time"),
        ]
    return part


def _initial(max_attempts: int, **places: int) -> dict[str, int]:
    if max_attempts < 1:
        raise ValueError(f"max_attempts: expected at least 1, got {max_attempts}")
    return {**places, **({"retries_left": max_attempts - 1} if max_attempts > 1 else {})}


def paper_net(guards: Optional[Mapping[str, Hook]] = None, actions: Optional[Mapping[str, Hook]] = None,
              max_attempts: int = 3) -> PetriNet:
    """The thesis's strategy (Fig. 11): found, approach while estimating, stop until the
    estimate converges, then stop estimating and reach with a pre-set arm configuration."""
    g, a = guards or {}, actions or {}
    transitions = [
        _t("found", {"search": 1}, {"track": 1}, g, a, "valid estimate"),
        _t("lost_tracking", {"track": 1}, {"search": 1}, g, a, "lost too long"),
        _t("close", {"track": 1, "base_moving": 1}, {"settle": 1, "base_stopped": 1}, g, a, "within stop distance"),
        _t("converged", {"settle": 1, "base_stopped": 1, "estimating": 1},
           {"reach": 1, "base_moving": 1, "not_estimating": 1}, g, a, "estimate converged"),
        _t("lost_settling", {"settle": 1, "base_stopped": 1}, {"search": 1, "base_moving": 1}, g, a, "lost too long"),
        *_grasp_part(g, a, max_attempts, {"not_estimating": 1}, {"estimating": 1}),
        *_timeouts(STAGES_PAPER, g, a, {"settle": {"base_stopped": 1}}),
    ]
    forbidden = [{s: 1, "estimating": 1} for s in ("reach", "descend", "grip", "lift")]  # stops estimating first
    return PetriNet("paper", _initial(max_attempts, search=1, base_moving=1, estimating=1), transitions,
                    forbidden=[*forbidden, {"settle": 1, "base_moving": 1}, {"done": 1, "failed": 1}])


def nonstop_net(guards: Optional[Mapping[str, Hook]] = None, actions: Optional[Mapping[str, Hook]] = None,
                max_attempts: int = 3) -> PetriNet:
    """The improved strategy (Fig. 18): the camera keeps the brick centred, the grasp pose is
    computed at run time from the estimate, and the base does not stop."""
    g, a = guards or {}, actions or {}
    transitions = [
        _t("found", {"search": 1}, {"track": 1}, g, a, "valid estimate"),
        _t("lost_tracking", {"track": 1}, {"search": 1}, g, a, "lost too long"),
        _t("in_reach", {"track": 1}, {"reach": 1}, g, a, "within reach, estimate good"),
        _t("lost_reaching", {"reach": 1}, {"search": 1}, g, a, "lost too long"),
        *_grasp_part(g, a, max_attempts, {}, {}),
        *_timeouts(STAGES_NONSTOP, g, a),
    ]
    return PetriNet("nonstop", _initial(max_attempts, search=1), transitions, forbidden=[{"done": 1, "failed": 1}])


def net_for(strategy: str, guards: Optional[Mapping[str, Hook]] = None,
            actions: Optional[Mapping[str, Hook]] = None, max_attempts: int = 3) -> PetriNet:
    if strategy not in STRATEGIES:
        raise ValueError(f"strategy: expected one of {STRATEGIES}, got {strategy!r}")
    return (paper_net if strategy == "paper" else nonstop_net)(guards, actions, max_attempts)
