"""The Petri net engine and the strategies' nets."""

import pytest

from brickfit.strategy import PetriNet, Transition
from brickfit.strategy.nets import STAGES, nonstop_net, paper_net


def two_step_net(**kw):
    return PetriNet("t", {"a": 2}, [Transition("ab", {"a": 2}, {"b": 1}, **kw), Transition("bc", {"b": 1}, {"c": 1})])


def test_firing_moves_tokens_and_is_logged():
    net = two_step_net()
    assert [t.name for t in net.enabled()] == ["ab"]
    net.fire("ab", time=0.5)
    assert net.marked() == {"b": 1}
    net.fire("bc", time=1.25)
    assert net.marked() == {"c": 1}
    assert [(f.time, f.transition, f.marking) for f in net.log] == [(0.5, "ab", (("b", 1),)), (1.25, "bc", (("c", 1),))]
    with pytest.raises(RuntimeError, match="not enabled"):
        net.fire("ab")
    net.reset()
    assert net.marked() == {"a": 2} and net.log == []


def test_arc_weights_and_guards_gate_firing():
    ctx = {"go": False}
    net = two_step_net(guard=lambda c: c["go"])
    assert net.enabled(ctx) == [] and net.step(ctx) == []
    ctx["go"] = True
    assert net.step(ctx, time=2.0) == ["ab", "bc"]
    assert net.marked() == {"c": 1}
    one = PetriNet("w", {"a": 1}, [Transition("ab", {"a": 2}, {"b": 1})])
    assert one.enabled() == []


def test_actions_run_on_firing():
    calls = []
    net = PetriNet("a", {"a": 1}, [Transition("ab", {"a": 1}, {"b": 1}, action=lambda c: calls.append(c))])
    net.step("ctx")
    assert calls == ["ctx"]


def test_a_loop_that_never_waits_is_reported():
    net = PetriNet("loop", {"a": 1}, [Transition("ab", {"a": 1}, {"b": 1}), Transition("ba", {"b": 1}, {"a": 1})])
    with pytest.raises(RuntimeError, match="more than 10 firings"):
        net.step(max_firings=10)


@pytest.mark.parametrize("kwargs, message", [
    ({"transitions": [Transition("x", {"a": 1}, {"zz": 1})], "places": ["a"]}, "unknown place 'zz'"),
    ({"transitions": [Transition("x", {}, {"a": 1})]}, "at least one input"),
    ({"transitions": [Transition("x", {"a": 1}, {"b": 1}), Transition("x", {"b": 1}, {"a": 1})]}, "unique"),
    ({"transitions": [Transition("x", {"a": 0}, {"b": 1})]}, "positive int"),
    ({"transitions": [Transition("x", {"a": 1}, {"b": 1})], "places": ["a", "b", "lonely"]}, "not connected"),
])
def test_malformed_nets_are_rejected(kwargs, message):
    with pytest.raises(ValueError, match=message):
        PetriNet("bad", {"a": 1}, **kwargs)


def test_forbidden_markings_are_found():
    # A net where a and b can both hold a token at once.
    net = PetriNet("f", {"s": 1}, [Transition("split", {"s": 1}, {"a": 1, "b": 1}),
                                   Transition("join", {"a": 1, "b": 1}, {"s": 1})],
                   forbidden=[{"a": 1, "b": 1}])
    assert net.violations() == [{"a": 1, "b": 1}]


@pytest.mark.parametrize("build", [paper_net, nonstop_net])
def test_strategy_nets_are_safe_and_can_finish(build):
    net = build()
    assert net.violations() == []
    reachable = [dict(m) for m in net.reachable()]
    assert any(m["done"] == 1 for m in reachable) and any(m["failed"] == 1 for m in reachable)
    assert all(sum(m.get(s, 0) for s in STAGES) == 1 for m in reachable)  # one stage token, always
    # The retry counter is conserved (2 retries by default) and giving up is reachable only with none left.
    assert all(m["retries_left"] + m["retries_used"] == 2 for m in reachable)
    dot = net.to_dot()
    assert dot.startswith(f'digraph "{net.name}"') and '"t:found"' in dot and "->" in dot


def test_paper_net_runs_its_four_stages_in_order():
    flags = set()
    events = ["found", "close", "converged", "above_plate", "at_grasp_pose", "attached", "lifted"]
    guards = {name: (lambda n: (lambda c: n in c))(name) for name in events}
    net = paper_net(guards)
    for t, event in enumerate(events):
        flags.add(event)
        net.step(flags, time=float(t))
    assert [f.transition for f in net.log] == events
    assert net.marked() == {"done": 1, "base_moving": 1, "not_estimating": 1, "retries_left": 2}


@pytest.mark.parametrize("build", [paper_net, nonstop_net])
def test_failed_lifts_are_retried_then_the_net_gives_up(build):
    """A lift that keeps failing: two retries (each back to search), then give_up_lift."""
    path = {"paper": ["found", "close", "converged"], "nonstop": ["found", "in_reach"]}[build().name]
    always = {"found", "close", "converged", "in_reach", "above_plate", "at_grasp_pose", "attached", "lift_failed",
              "give_up_lift", "retreated"}
    net = build({n: (lambda c: True) for n in always}, max_attempts=3)
    fired = []
    while not net.marked().get("failed") and len(fired) < 40:
        first = net.enabled()[0]  # in the listed order, as step() fires them
        net.fire(first)
        fired.append(first.name)
    attempt = path + ["above_plate", "at_grasp_pose", "attached"]
    assert fired == (attempt + ["lift_failed", "retreated"]) * 2 + attempt + ["give_up_lift"]
    assert net.marked()["failed"] == 1 and net.marked()["retries_used"] == 2


def test_the_engine_catches_a_guard_with_a_side_effect():
    state = {"magnet": False}

    def impure(_):
        state["magnet"] = True  # switching something on while being asked
        return True

    net = PetriNet("impure", {"a": 1}, [Transition("ab", {"a": 1}, {"b": 1}, guard=impure)],
                   guard_state=lambda: dict(state))
    with pytest.raises(RuntimeError, match="guard of 'ab' changed the state"):
        net.step()
    pure = PetriNet("pure", {"a": 1}, [Transition("ab", {"a": 1}, {"b": 1}, guard=lambda _: state["magnet"])],
                    guard_state=lambda: dict(state))
    assert pure.evaluate_guards() == {"ab": True} and pure.step() == ["ab"]


def test_draw_writes_dot_and_png_when_graphviz_exists(tmp_path):
    import shutil

    png = paper_net().draw(tmp_path / "paper")
    assert (tmp_path / "paper.dot").read_text().startswith('digraph "paper"')
    if shutil.which("dot"):
        assert png is not None and png.read_bytes()[:4] == b"\x89PNG"
    else:
        assert png is None
