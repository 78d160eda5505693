"""A small place/transition Petri net engine with guards, actions and a firing log.

A transition is enabled when each of its input places holds at least the tokens it takes and
its guard (if any) is true for the context; firing it takes those tokens, puts its output
tokens, runs its action and logs the firing with the (simulation) time. Guards and actions get
one argument, a context object of the caller's choosing (the robot's interfaces, say).

Guards must be pure predicates: the engine may evaluate a guard more than once per step, and
every effect belongs to a transition's action. ``guard_state`` makes the engine enforce it: a
callable returning a digest of everything the guards could change (compared with ``==``);
with it, every guard evaluation is checked to leave the digest as it was.
"""

from __future__ import annotations

import shutil
import subprocess
from collections import deque
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterable, Mapping, Optional

Marking = dict[str, int]


@dataclass(frozen=True)
class Transition:
    name: str
    inputs: Mapping[str, int]
    outputs: Mapping[str, int]
    guard: Optional[Callable[[Any], bool]] = None
    action: Optional[Callable[[Any], None]] = None
    label: str = ""  # what the guard waits for, for pictures and logs


@dataclass(frozen=True)
class Firing:
    time: float
    transition: str
    marking: tuple[tuple[str, int], ...]  # after the firing, places with tokens only


@dataclass
class PetriNet:
    """Places with an initial marking, transitions, and markings that must never be
    reachable (``forbidden``: a marking is forbidden when it holds at least those tokens)."""

    name: str
    initial: Mapping[str, int]
    transitions: list[Transition]
    places: Optional[Iterable[str]] = None  # all places; default: those the transitions use
    forbidden: list[Mapping[str, int]] = field(default_factory=list)
    guard_state: Optional[Callable[[], Any]] = None  # see the module's docstring

    def __post_init__(self) -> None:
        used = {p for t in self.transitions for p in (*t.inputs, *t.outputs)} | set(self.initial)
        self.places = list(self.places) if self.places is not None else sorted(used)
        self.validate()
        self.marking: Marking = {p: int(self.initial.get(p, 0)) for p in self.places}
        self.log: list[Firing] = []

    def validate(self) -> None:
        """Raises ValueError unless the net is well-formed."""
        places = set(self.places)
        names = [t.name for t in self.transitions]
        duplicates = sorted({n for n in names if names.count(n) > 1})
        if duplicates:
            raise ValueError(f"transitions: names must be unique, repeated: {duplicates}")
        for t in self.transitions:
            if not t.inputs:
                raise ValueError(f"transition {t.name!r}: expected at least one input place")
            for p, n in (*t.inputs.items(), *t.outputs.items()):
                if p not in places:
                    raise ValueError(f"transition {t.name!r}: unknown place {p!r}")
                if not isinstance(n, int) or n < 1:
                    raise ValueError(f"transition {t.name!r}: arc weight of {p!r} must be a positive int, got {n!r}")
        for p, n in self.initial.items():
            if p not in places or not isinstance(n, int) or n < 0:
                raise ValueError(f"initial: expected non-negative token counts on known places, got {p!r}: {n!r}")
        for m in self.forbidden:
            unknown = set(m) - places
            if unknown:
                raise ValueError(f"forbidden: unknown places {sorted(unknown)}")
        used = {p for t in self.transitions for p in (*t.inputs, *t.outputs)}
        if places - used:
            raise ValueError(f"places: not connected to any transition: {sorted(places - used)}")

    # --- running -----------------------------------------------------------------------------
    def reset(self) -> None:
        self.marking = {p: int(self.initial.get(p, 0)) for p in self.places}
        self.log = []

    def _has_tokens(self, t: Transition, marking: Mapping[str, int]) -> bool:
        return all(marking.get(p, 0) >= n for p, n in t.inputs.items())

    def holds(self, t: Transition, context: Any = None) -> bool:
        """Evaluates ``t``'s guard (True without one), checking it is pure when the net has
        a ``guard_state``."""
        if t.guard is None:
            return True
        if self.guard_state is None:
            return bool(t.guard(context))
        before = self.guard_state()
        value = bool(t.guard(context))
        if self.guard_state() != before:
            raise RuntimeError(f"net {self.name!r}: the guard of {t.name!r} changed the state it was evaluated on")
        return value

    def enabled(self, context: Any = None) -> list[Transition]:
        return [t for t in self.transitions if self._has_tokens(t, self.marking) and self.holds(t, context)]

    def evaluate_guards(self, context: Any = None) -> dict[str, bool]:
        """Every transition's guard, whatever the marking (for tests and logs)."""
        return {t.name: self.holds(t, context) for t in self.transitions}

    def fire(self, transition: str | Transition, context: Any = None, time: float = 0.0) -> None:
        t = transition if isinstance(transition, Transition) else self._by_name(transition)
        if not self._has_tokens(t, self.marking):
            raise RuntimeError(f"transition {t.name!r} is not enabled in marking {self.marked()}")
        for p, n in t.inputs.items():
            self.marking[p] -= n
        for p, n in t.outputs.items():
            self.marking[p] += n
        if t.action is not None:
            t.action(context)
        self.log.append(Firing(time, t.name, tuple(sorted(self.marked().items()))))

    def step(self, context: Any = None, time: float = 0.0, max_firings: int = 100) -> list[str]:
        """Fires enabled transitions, in their listed order, until none is; returns their names.

        Raises RuntimeError after ``max_firings`` firings in one step (a loop that never waits)."""
        fired: list[str] = []
        while True:
            ready = self.enabled(context)
            if not ready:
                return fired
            if len(fired) >= max_firings:
                raise RuntimeError(f"net {self.name!r}: more than {max_firings} firings in one step: {fired[-5:]}")
            self.fire(ready[0], context, time)
            fired.append(ready[0].name)

    def marked(self) -> Marking:
        """The places that hold tokens."""
        return {p: n for p, n in self.marking.items() if n}

    def _by_name(self, name: str) -> Transition:
        for t in self.transitions:
            if t.name == name:
                return t
        raise ValueError(f"transition: no transition named {name!r} in net {self.name!r}")

    # --- analysis ----------------------------------------------------------------------------
    def reachable(self, max_markings: int = 100_000) -> set[tuple[tuple[str, int], ...]]:
        """Every marking reachable from the initial one when any guard may be true.

        Raises RuntimeError past ``max_markings`` (an unbounded net)."""
        start = tuple(sorted((p, int(self.initial.get(p, 0))) for p in self.places))
        seen = {start}
        queue = deque([start])
        while queue:
            m = dict(queue.popleft())
            for t in self.transitions:
                if not self._has_tokens(t, m):
                    continue
                nxt = dict(m)
                for p, n in t.inputs.items():
                    nxt[p] -= n
                for p, n in t.outputs.items():
                    nxt[p] += n
                key = tuple(sorted(nxt.items()))
                if key not in seen:
                    if len(seen) >= max_markings:
                        raise RuntimeError(f"net {self.name!r}: more than {max_markings} reachable markings")
                    seen.add(key)
                    queue.append(key)
        return seen

    def violations(self) -> list[Marking]:
        """Reachable markings that contain a forbidden one (should be empty)."""
        bad = []
        for key in self.reachable():
            m = dict(key)
            if any(all(m.get(p, 0) >= n for p, n in f.items()) for f in self.forbidden):
                bad.append({p: n for p, n in m.items() if n})
        return bad

    # --- pictures ----------------------------------------------------------------------------
    def to_dot(self) -> str:
        """Graphviz DOT: places as circles (with their tokens), transitions as boxes."""
        lines = [f'digraph "{self.name}" {{', "  rankdir=LR;", '  node [fontname="Helvetica"];']
        for p in self.places:
            dots = "&#9679;" * self.marking.get(p, 0) if self.marking.get(p, 0) <= 3 else str(self.marking[p])
            lines.append(f'  "{p}" [shape=circle, label="{p}\\n{dots}"];')
        for t in self.transitions:
            label = t.name + (f"\\n[{t.label}]" if t.label else "")
            lines.append(f'  "t:{t.name}" [shape=box, style=filled, fillcolor=gray85, label="{label}"];')
            for p, n in t.inputs.items():
                lines.append(f'  "{p}" -> "t:{t.name}"' + (f' [label="{n}"]' if n > 1 else "") + ";")
            for p, n in t.outputs.items():
                lines.append(f'  "t:{t.name}" -> "{p}"' + (f' [label="{n}"]' if n > 1 else "") + ";")
        lines.append("}")
        return "\n".join(lines) + "\n"

    def draw(self, path: str | Path) -> Optional[Path]:
        """Writes ``path`` (.dot always; .png too when Graphviz's ``dot`` is installed).
        Returns the PNG's path, or None without Graphviz."""
        path = Path(path)
        dot_path = path.with_suffix(".dot")
        dot_path.write_text(self.to_dot())
        exe = shutil.which("dot")
        if exe is None:
            return None
        png = path.with_suffix(".png")
        subprocess.run([exe, "-Tpng", str(dot_path), "-o", str(png)], check=True, capture_output=True)
        return png
