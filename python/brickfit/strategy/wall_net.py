"""The wall-building net (docs/wall.md): the improved strategy's grasp (thesis sec. 6.1, Fig. 18)
in a cycle that carries each brick to the wall and lays it, with failure places and retries.

Stage places (one token moves through them, as in :mod:`~brickfit.strategy.nets`):

- ``select``: the next brick of the pattern (``next_brick`` takes one of ``to_place``'s tokens
  and marks ``laying``), or ``complete`` once ``placed`` holds all ``n_bricks``;
- the grasp of the nonstop net: ``search``, ``track``, ``reach``, ``descend``, ``grip``,
  ``lift`` (``retreat`` after a missed grip or a failed lift, then search again);
- ``stow``: the arm to the carry posture (magnet over the base, the brick clear of it);
- ``transport``: drive to the approach point, out from the brick's slot across the wall;
- ``sight``: the base stopped there and turned to face the slot, the camera looks at the
  wall's base near its segment's end and the estimate is made from the edge and the end it
  sees (or kept, when it sees too little), so the drive in is not the odometry's alone (``WallConfig.sight``, off by
  default: then ``sighted`` fires in the same step as ``near_wall``);
- ``align``: turn to the wall and drive in to the placing stand-off;
- ``survey``: the base stopped, the camera looks at the wall's base (its nearer end; with a blue brick the
  slot) and the estimate of the base frame is made from what it sees;
- ``place_hover``: the brick above its slot; ``lower``: straight down onto the slot;
- ``rise``: the brick met something well above its slot on the way down (``blocked``: the
  magnet ``blocked_lag`` above its command, as the encoders have it: the brick on its laid
  neighbour, the estimate along the segment off), so it is lifted back up (one retry) and the
  base looked at again (``risen``: the survey, as after ``arrived``);
- ``release``: the magnet off; ``withdraw``: the arm up and back to the look posture;
- ``inspect``: the placed brick looked at, its placement measured; then ``select``, or, when
  it lies off its slot by more than the tolerance, ``adjust`` (one retry):
- ``regrasp``: the magnet down onto the laid brick's plate where the inspection saw it;
  ``regrip``: the magnet on, until contact (``reattached``: then ``place_hover`` again, the
  brick in the magnet's frame from the inspection's pose) or not (``regrip_missed``: the arm
  withdraws, the brick is looked at again);
- ``recover``: a brick lost on the way (contact gone before the release): back to search;
- ``built`` or ``failed``.

Resource places, checked by :meth:`PetriNet.violations` (tests/test_wall_build.py):
``stowed`` / ``arm_out`` (the magnet down at a brick or a slot: the robot never drives in
search, track, transport or align with the arm out), ``away_from_wall`` / ``at_wall`` (only
``arrived`` puts the robot at the wall; ``inspected``, ``realign`` and ``recovered`` take it
away: survey, place_hover, lower, rise, release, withdraw, inspect, regrasp and regrip happen only at the wall, so
``set_down``, the one transition that lets a brick go on purpose, fires only there),
``magnet_off`` / ``magnet_on`` (no carrying stage without a brick on the magnet). What the
places do not cover: a time out (``timeout_*``) or a give-up switches the magnet off where the
robot is, brick or not; a missed grip or a failed lift lets go at the pile. Retries are one pool for the whole build
(``retries_left``): a missed grip, a failed lift, a dropped brick, a blocked lowering or an
adjustment each use one.
"""

from __future__ import annotations

from typing import Any, Callable, Mapping, Optional

from brickfit.strategy.nets import _t
from brickfit.strategy.petri import PetriNet, Transition

Hook = Callable[[Any], Any]
WALL_STAGES = ("select", "search", "track", "reach", "descend", "grip", "lift", "retreat", "stow", "transport",
               "sight", "align", "survey", "place_hover", "lower", "rise", "release", "withdraw", "inspect", "regrasp",
               "regrip", "recover", "built", "failed")
DRIVING_STAGES = ("search", "track", "transport", "align")  # the base drives at speed
CARRYING_STAGES = ("stow", "transport", "sight", "align", "survey", "place_hover", "lower", "rise")  # a brick on the magnet


def wall_net(n_bricks: int, guards: Optional[Mapping[str, Hook]] = None, actions: Optional[Mapping[str, Hook]] = None,
             retries: int = 3) -> PetriNet:
    """The net for a wall of ``n_bricks`` bricks with ``retries`` retries in all."""
    if not isinstance(n_bricks, int) or n_bricks < 1:
        raise ValueError(f"n_bricks: expected a whole number >= 1, got {n_bricks!r}")
    if not isinstance(retries, int) or retries < 0:
        raise ValueError(f"retries: expected a whole number >= 0, got {retries!r}")
    g, a = guards or {}, actions or {}
    on, off = {"magnet_on": 1}, {"magnet_off": 1}
    arm_out, stowed = {"arm_out": 1}, {"stowed": 1}
    retry, used = {"retries_left": 1}, {"retries_used": 1}
    transitions: list[Transition] = [
        _t("complete", {"select": 1, "placed": n_bricks}, {"built": 1, "placed": n_bricks}, g, a, "every brick laid"),
        _t("next_brick", {"select": 1, "to_place": 1}, {"search": 1, "laying": 1}, g, a, "the pattern's next brick"),
        # The grasp (the nonstop net's, nets.nonstop_net; its guards and actions by these names).
        _t("found", {"search": 1}, {"track": 1}, g, a, "valid estimate"),
        _t("lost_tracking", {"track": 1}, {"search": 1}, g, a, "lost too long"),
        _t("in_reach", {"track": 1}, {"reach": 1}, g, a, "within reach, estimate good"),
        _t("lost_reaching", {"reach": 1}, {"search": 1}, g, a, "lost too long"),
        _t("above_plate", {"reach": 1, **stowed}, {"descend": 1, **arm_out}, g, a, "arm at the hover pose"),
        _t("at_grasp_pose", {"descend": 1, **off}, {"grip": 1, **on}, g, a, "arm on the plate: magnet on"),
        _t("attached", {"grip": 1}, {"lift": 1}, g, a, "magnet contact"),
        _t("lifted", {"lift": 1}, {"stow": 1}, g, a, "contact kept, magnet 10 cm up for 1 s"),
        _t("grip_missed", {"grip": 1, **on, **retry}, {"retreat": 1, **off, **used}, g, a, "no contact"),
        _t("lift_failed", {"lift": 1, **on, **retry}, {"retreat": 1, **off, **used}, g, a, "grip lost or not up"),
        _t("retreated", {"retreat": 1, **arm_out}, {"search": 1, **stowed}, g, a, "arm back: look again"),
        # Carry.
        _t("stowed_arm", {"stow": 1, **arm_out}, {"transport": 1, **stowed}, g, a, "arm in the carry posture"),
        _t("near_wall", {"transport": 1}, {"sight": 1}, g, a, "at the approach point"),
        _t("sighted", {"sight": 1}, {"align": 1}, g, a, "the base seen from there (or not)"),
        _t("arrived", {"align": 1, "away_from_wall": 1}, {"survey": 1, "at_wall": 1}, g, a, "at the stand-off"),
        # Place.
        _t("realign", {"survey": 1, "at_wall": 1}, {"align": 1, "away_from_wall": 1}, g, a,
           "the base seen: the stand-off is elsewhere"),
        _t("surveyed", {"survey": 1, **stowed}, {"place_hover": 1, **arm_out}, g, a, "the base seen"),
        _t("over_slot", {"place_hover": 1}, {"lower": 1}, g, a, "brick above its slot"),
        # A brick set down on something above its slot (its laid neighbour): up again, look again.
        _t("blocked", {"lower": 1, **retry}, {"rise": 1, **used}, g, a, "brick stopped above its slot"),
        _t("risen", {"rise": 1, **arm_out}, {"survey": 1, **stowed}, g, a, "brick back up: look again"),
        _t("set_down", {"lower": 1, "at_wall": 1, **on}, {"release": 1, "at_wall": 1, **off}, g, a,
           "brick on its slot: magnet off"),
        _t("let_go", {"release": 1}, {"withdraw": 1}, g, a, "magnet off a moment"),
        _t("withdrawn", {"withdraw": 1, **arm_out}, {"inspect": 1, **stowed}, g, a, "arm back in the look posture"),
        _t("inspected", {"inspect": 1, "laying": 1, "at_wall": 1}, {"select": 1, "placed": 1, "away_from_wall": 1},
           g, a, "placement measured"),
        # Adjust: a brick laid off its slot is gripped again where it lies and placed again.
        _t("adjust", {"inspect": 1, **stowed, **retry}, {"regrasp": 1, **arm_out, **used}, g, a,
           "placement off by more than the tolerance"),
        _t("regripped", {"regrasp": 1, "at_wall": 1, **off}, {"regrip": 1, "at_wall": 1, **on}, g, a,
           "magnet on the laid brick's plate: magnet on"),
        _t("reattached", {"regrip": 1}, {"place_hover": 1}, g, a, "magnet contact"),
        _t("regrip_missed", {"regrip": 1, **on}, {"withdraw": 1, **off}, g, a, "no contact: look again"),
        # A brick lost between the lift and the release: pick one again.
        *[_t(f"dropped_{s}", {s: 1, **on, **retry, **(arm_out if s in ("stow", "place_hover", "lower", "rise") else stowed)},
             {"recover": 1, **off, **used, **stowed}, g, a, "contact lost")
          for s in CARRYING_STAGES],
        _t("recovered", {"recover": 1, "at_wall": 1}, {"search": 1, "away_from_wall": 1}, g, a, "arm back (at the wall)"),
        _t("recovered_away", {"recover": 1, "away_from_wall": 1}, {"search": 1, "away_from_wall": 1}, g, a,
           "arm back"),
    ]
    # Out of retries, or out of time: the build fails where it is.
    for s in ("grip", "lift"):
        transitions.append(_t(f"give_up_{s}", {s: 1}, {"failed": 1}, g, a, "no retry left"))
    for s in CARRYING_STAGES:
        transitions.append(_t(f"give_up_{s}", {s: 1}, {"failed": 1}, g, a, "brick lost, no retry left"))
    for s in WALL_STAGES[:-2]:
        transitions.append(_t(f"timeout_{s}", {s: 1}, {"failed": 1}, g, a, "build time out"))
    forbidden = [{s: 1, "arm_out": 1} for s in DRIVING_STAGES]
    forbidden += [{s: 1, "away_from_wall": 1} for s in ("survey", "place_hover", "lower", "rise", "release",
                                                       "withdraw", "inspect", "regrasp", "regrip")]
    forbidden += [{s: 1, "magnet_off": 1} for s in CARRYING_STAGES]
    forbidden += [{"built": 1, "to_place": 1}, {"built": 1, "laying": 1}, {"built": 1, "failed": 1}]
    initial = {"select": 1, "to_place": n_bricks, "stowed": 1, "away_from_wall": 1, "magnet_off": 1}
    if retries:
        initial["retries_left"] = retries
    return PetriNet("wall", initial, transitions, forbidden=forbidden)
