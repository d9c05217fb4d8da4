"""The modes of the hybrid automaton (figure 5.4) and its one transition table.

Every transition the supervisor can take is a row of `TRANSITIONS`; an event
a mode has no row for raises `TransitionError` and leaves the mode as it was.

The events are computed by `avoidd.supervisor.guards` each tick:

* ``NO_RISK``: condition C (collision risk, definition 26) does not hold;
* ``RISK``: C holds, both maneuvers stay viable under the mission command;
* ``LEFT_FAILS`` / ``RIGHT_FAILS``: condition L (eq. 5.6) / R (eq. 5.5)
  holds under the mission command, the other maneuver stays viable;
* ``AVOID_LEFT`` / ``AVOID_RIGHT``: under the mission command both would
  fail, so the named maneuver, still viable, starts;
* ``HOLD``: during a maneuver, the mission is not yet safe to resume;
* ``RELEASE`` / ``RELEASE_CLEAR``: the maneuver ends (see the release rule in
  `avoidd.supervisor.supervisor`), with or without collision risk.
"""

from __future__ import annotations

from enum import Enum
from types import MappingProxyType
from typing import Mapping

from avoidd.errors import TransitionError


class Mode(str, Enum):
    STANDBY = "standby"
    TEST = "test"
    FAIL_LEFT = "fail_left"
    FAIL_RIGHT = "fail_right"
    AVOID_LEFT = "avoid_left"
    AVOID_RIGHT = "avoid_right"

    @property
    def avoiding(self) -> bool:
        return self in (Mode.AVOID_LEFT, Mode.AVOID_RIGHT)


class Event(str, Enum):
    NO_RISK = "no_risk"
    RISK = "risk"
    LEFT_FAILS = "left_fails"
    RIGHT_FAILS = "right_fails"
    AVOID_LEFT = "avoid_left"
    AVOID_RIGHT = "avoid_right"
    HOLD = "hold"
    RELEASE = "release"
    RELEASE_CLEAR = "release_clear"


_WATCHING = {
    Event.NO_RISK: Mode.STANDBY,
    Event.RISK: Mode.TEST,
    Event.LEFT_FAILS: Mode.FAIL_LEFT,
    Event.RIGHT_FAILS: Mode.FAIL_RIGHT,
    Event.AVOID_LEFT: Mode.AVOID_LEFT,
    Event.AVOID_RIGHT: Mode.AVOID_RIGHT,
}

# mode -> event -> next mode. Read it as figure 5.4 with the exits the thesis leaves open.
TRANSITIONS: Mapping[Mode, Mapping[Event, Mode]] = MappingProxyType(
    {
        Mode.STANDBY: MappingProxyType(dict(_WATCHING)),
        Mode.TEST: MappingProxyType(dict(_WATCHING)),
        Mode.FAIL_LEFT: MappingProxyType(dict(_WATCHING)),
        Mode.FAIL_RIGHT: MappingProxyType(dict(_WATCHING)),
        Mode.AVOID_LEFT: MappingProxyType(
            {Event.HOLD: Mode.AVOID_LEFT, Event.RELEASE: Mode.TEST, Event.RELEASE_CLEAR: Mode.STANDBY}
        ),
        Mode.AVOID_RIGHT: MappingProxyType(
            {Event.HOLD: Mode.AVOID_RIGHT, Event.RELEASE: Mode.TEST, Event.RELEASE_CLEAR: Mode.STANDBY}
        ),
    }
)


def next_mode(mode: Mode, event: Event) -> Mode:
    """phi(q, event) of the hybrid automaton (section 3.4): the table's entry, or TransitionError."""
    try:
        return TRANSITIONS[mode][event]
    except KeyError:
        raise TransitionError(f"event {event.value!r} is not allowed in mode {mode.value!r}") from None
