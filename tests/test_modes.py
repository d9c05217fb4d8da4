"""The transition table: every entry exercised, every other (mode, event) pair refused."""

from __future__ import annotations

import pytest

from avoidd.errors import TransitionError
from avoidd.supervisor.modes import TRANSITIONS, Event, Mode, next_mode

ENTRIES = [(mode, event, nxt) for mode, row in TRANSITIONS.items() for event, nxt in row.items()]
ILLEGAL = [(mode, event) for mode in Mode for event in Event if event not in TRANSITIONS[mode]]

# Figure 5.4 read as a table (the thesis' own arrows), plus the exits it leaves open.
EXPECTED = {
    (Mode.STANDBY, Event.RISK): Mode.TEST,  # condition C
    (Mode.TEST, Event.LEFT_FAILS): Mode.FAIL_LEFT,  # condition L
    (Mode.TEST, Event.RIGHT_FAILS): Mode.FAIL_RIGHT,  # condition R
    (Mode.FAIL_LEFT, Event.AVOID_RIGHT): Mode.AVOID_RIGHT,  # the remaining maneuver fails next
    (Mode.FAIL_RIGHT, Event.AVOID_LEFT): Mode.AVOID_LEFT,
    (Mode.TEST, Event.AVOID_LEFT): Mode.AVOID_LEFT,  # both fail at once
    (Mode.TEST, Event.NO_RISK): Mode.STANDBY,
    (Mode.AVOID_LEFT, Event.HOLD): Mode.AVOID_LEFT,
    (Mode.AVOID_LEFT, Event.RISK): Mode.TEST,  # released: the guards decide where to
    (Mode.AVOID_LEFT, Event.RIGHT_FAILS): Mode.FAIL_RIGHT,
    (Mode.AVOID_RIGHT, Event.NO_RISK): Mode.STANDBY,
}


def test_every_mode_has_a_row() -> None:
    assert set(TRANSITIONS) == set(Mode)


@pytest.mark.parametrize(("mode", "event", "nxt"), ENTRIES, ids=[f"{m.value}-{e.value}" for m, e, _ in ENTRIES])
def test_every_entry(mode: Mode, event: Event, nxt: Mode) -> None:
    assert next_mode(mode, event) is nxt


@pytest.mark.parametrize(("key", "nxt"), EXPECTED.items(), ids=[f"{k[0].value}-{k[1].value}" for k in EXPECTED])
def test_figure_5_4_arrows(key: tuple[Mode, Event], nxt: Mode) -> None:
    assert TRANSITIONS[key[0]][key[1]] is nxt


@pytest.mark.parametrize(("mode", "event"), ILLEGAL, ids=[f"{m.value}-{e.value}" for m, e in ILLEGAL])
def test_illegal_event_raises_and_leaves_the_mode(mode: Mode, event: Event) -> None:
    current = mode
    with pytest.raises(TransitionError, match=event.value):
        current = next_mode(current, event)
    assert current is mode


def test_a_maneuver_hands_over_to_the_other_side_but_never_restarts_itself() -> None:
    assert TRANSITIONS[Mode.AVOID_LEFT][Event.AVOID_RIGHT] is Mode.AVOID_RIGHT
    assert Event.AVOID_LEFT not in TRANSITIONS[Mode.AVOID_LEFT]
    assert Event.AVOID_RIGHT not in TRANSITIONS[Mode.AVOID_RIGHT]


def test_table_is_read_only() -> None:
    with pytest.raises(TypeError):
        TRANSITIONS[Mode.STANDBY][Event.RISK] = Mode.AVOID_LEFT  # type: ignore[index]
