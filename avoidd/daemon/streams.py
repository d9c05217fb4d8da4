"""Telemetry the autopilot can give: the stream rates to ask for, what it granted, and what arrives.

`StreamRates` decides the rates of the position, ATTITUDE and HEARTBEAT streams the daemon asks for
(MAV_CMD_SET_MESSAGE_INTERVAL). ArduPilot sends a message at most at 0.8 SCHED_LOOP_RATE and
answers a faster request MAV_RESULT_DENIED ("Requested rate for message ID 33 too fast"), keeping
its default stream (1 Hz on ArduPlane). So the rate asked is the fastest *regular* rate the
autopilot can give: SCHED_LOOP_RATE / n, for the smallest whole n that brings it under both the
wanted rate and 0.8 SCHED_LOOP_RATE (ArduPlane's default 50 Hz loop: 25 Hz; ArduCopter's 400 Hz:
the wanted 50). Until SCHED_LOOP_RATE is read, a plane asks for at most 25 Hz. A denied request
steps that stream down to the next such rate (or down `LADDER`) and asks again at once. The
acknowledgement does not name the message: ArduPilot answers commands in order, so each COMMAND_ACK
of 511 answers the oldest request still outstanding; a request unanswered for ACK_TIMEOUT_S counts
as lost (so that one lost frame does not shift the answers for good).

`Arrivals` measures what arrives: the median interval between receptions of each stream. The
daemon does not engage while the state a tick uses can be older than epsilon covers
(`coverage_problem`: one interval plus the jitter of delivery against min(the latency budget
(eps - U tau / 2) / U, failsafe.telemetry_timeout_s)); it never flies blind between two samples of a
slow stream. No I/O, no clock: times are given.

>>> s = StreamRates("ardupilot", "plane", "global", wanted_hz=50.0)
>>> [(m, hz) for m, hz in s.requests(0.0)]
[(33, 25.0), (30, 25.0), (0, 10.0)]
>>> s.on_loop_rate(50.0), s.rates_hz[33]
(False, 25.0)
>>> s.on_ack(2, 0.1).rate_hz  # denied after all: the next regular rate down
16.666666666666668
"""

from __future__ import annotations

import collections
import math
import statistics
from typing import NamedTuple

MSG_HEARTBEAT, MSG_ATTITUDE, MSG_LOCAL_POSITION_NED, MSG_GLOBAL_POSITION_INT = 0, 30, 32, 33
MESSAGE_NAMES = {
    0: "HEARTBEAT",
    30: "ATTITUDE",
    32: "LOCAL_POSITION_NED",
    33: "GLOBAL_POSITION_INT",
    168: "WIND",
    231: "WIND_COV",
}
HEARTBEAT_LISTEN_HZ = 10.0  # a pilot's mode change must stop the setpoints within 0.1 s, not 1 s
ARDUPILOT_STREAM_SHARE = 0.8  # ArduPilot streams a message at most at 0.8 SCHED_LOOP_RATE (cap_message_interval)
PLANE_FIRST_HZ = 25.0  # a plane's first request, before SCHED_LOOP_RATE is known (its default loop is 50 Hz)
LADDER = (100.0, 50.0, 25.0, 20.0, 10.0, 5.0, 2.0, 1.0)  # the step-down without a known loop rate
MIN_RATE_HZ = 1.0
MAV_RESULT_ACCEPTED = 0
MIN_ARRIVALS = 3  # receptions before a stream's rate counts as measured
MEASURING = "telemetry rate not measured yet"  # a reason not to engage that is no refusal to announce
ACK_TIMEOUT_S = 1.5  # a request unanswered this long counts as lost


class Retry(NamedTuple):
    """A refused stream: the rate to ask for now (None: none left to try), and what to say."""

    msg_id: int
    rate_hz: float | None
    why: str


def regular_rate_hz(wanted_hz: float, loop_hz: float) -> float:
    """loop / n for the smallest whole n with loop / n <= min(wanted, 0.8 loop): a rate the loop keeps evenly."""
    cap = min(wanted_hz, ARDUPILOT_STREAM_SHARE * loop_hz)
    n = max(1, math.ceil(loop_hz / cap - 1e-9))
    return loop_hz / n


class StreamRates:
    """The rate asked for each stream, the requests outstanding, and what the autopilot granted."""

    def __init__(
        self,
        flavour: str,
        vehicle_type: str,
        position_source: str,
        wanted_hz: float,
        extra: tuple[tuple[int, float], ...] = (),
    ) -> None:
        self.ardupilot = flavour == "ardupilot"
        pos = MSG_GLOBAL_POSITION_INT if position_source == "global" else MSG_LOCAL_POSITION_NED
        self.fast = (pos, MSG_ATTITUDE)  # the streams the tick flies by
        first = min(wanted_hz, PLANE_FIRST_HZ) if vehicle_type == "plane" else wanted_hz
        self.wanted_hz = wanted_hz
        self.rates_hz: dict[int, float] = {pos: first, MSG_ATTITUDE: first, MSG_HEARTBEAT: HEARTBEAT_LISTEN_HZ}
        self.rates_hz.update(extra)  # more streams as (message id, Hz): the wind's (avoidd.daemon.wind_source)
        self.granted_hz: dict[int, float] = {}
        self.loop_hz: float | None = None
        self._outstanding: collections.deque[tuple[float, int, float]] = collections.deque()  # (sent, msg, Hz)

    def requests(self, now_s: float) -> list[tuple[int, float]]:
        """A round of requests (message id, Hz) for every stream, sent at `now_s`."""
        out = list(self.rates_hz.items())
        self._outstanding.extend((now_s, m, hz) for m, hz in out)
        return out

    def on_loop_rate(self, loop_hz: float) -> bool:
        """ArduPilot's SCHED_LOOP_RATE arrived: whether the fast streams' rates changed (ask again)."""
        if not (self.ardupilot and math.isfinite(loop_hz) and loop_hz > 0.0):
            return False
        self.loop_hz = loop_hz
        rate = regular_rate_hz(self.wanted_hz, loop_hz)
        changed = any(self.rates_hz[m] != rate for m in self.fast)
        for m in self.fast:
            self.rates_hz[m] = rate
        return changed

    def on_ack(self, result: int, now_s: float) -> Retry | None:
        """A COMMAND_ACK of SET_MESSAGE_INTERVAL at `now_s`: what to say and ask again if it was refused, or None."""
        while self._outstanding and now_s - self._outstanding[0][0] > ACK_TIMEOUT_S:
            self._outstanding.popleft()  # lost, or its answer was
        if not self._outstanding:
            return None
        _, msg, rate = self._outstanding.popleft()
        if result == MAV_RESULT_ACCEPTED:
            self.granted_hz[msg] = rate
            return None
        name = MESSAGE_NAMES.get(msg, str(msg))
        lower = self._lower(rate)
        if lower is None:
            return Retry(msg, None, f"{name} at {rate:g} Hz refused by the autopilot (MAV_RESULT {result}): giving up")
        self.rates_hz[msg] = lower
        self._outstanding.append((now_s, msg, lower))
        why = f"{name} at {rate:g} Hz refused by the autopilot (MAV_RESULT {result}): asking for {lower:g} Hz"
        return Retry(msg, lower, why)

    def _lower(self, rate_hz: float) -> float | None:
        if self.loop_hz is not None:
            n = math.ceil(self.loop_hz / rate_hz - 1e-9) + 1
            lower = self.loop_hz / n
        else:
            lower = next((r for r in LADDER if r < rate_hz - 1e-9), MIN_RATE_HZ / 2)
        return lower if lower >= MIN_RATE_HZ else None


class Arrivals:
    """Receptions of the position and ATTITUDE streams (service clock): their measured intervals."""

    def __init__(self, window: int = 25) -> None:
        self._rx: dict[str, collections.deque[float]] = {
            "position": collections.deque(maxlen=window),
            "attitude": collections.deque(maxlen=window),
        }

    def add(self, stream: str, rx_s: float) -> None:
        self._rx[stream].append(rx_s)

    def interval_s(self, stream: str) -> float | None:
        """The median interval between the last receptions of `stream`, None before MIN_ARRIVALS."""
        rx = self._rx[stream]
        if len(rx) < MIN_ARRIVALS:
            return None
        return statistics.median(b - a for a, b in zip(rx, list(rx)[1:], strict=False))

    def slowest_s(self) -> tuple[str, float] | None:
        """The stream with the longest median interval, and that interval; None until both are measured."""
        found = [(s, self.interval_s(s)) for s in self._rx]
        known = [(i, s) for s, i in found if i is not None]
        if len(known) < len(found):
            return None
        i, s = max(known)
        return s, i


def coverage_problem(arrivals: Arrivals, jitter_s: float, covered_s: float) -> str | None:
    """Why the telemetry is too slow for epsilon (None: it is not), for a refusal's message.

    The newest sample a tick uses is at most one interval old, plus what its delivery waited beyond
    the fastest (`jitter_s`, `avoidd.daemon.conformance.AgeEstimator`); `covered_s` is what epsilon and
    the telemetry timeout allow.
    """
    slowest = arrivals.slowest_s()
    if slowest is None:
        return MEASURING
    stream, interval = slowest
    worst = interval + max(0.0, jitter_s)
    if worst <= covered_s:
        return None
    return (
        f"{stream} telemetry at {1.0 / interval:.1f} Hz: a state up to {1e3 * worst:.0f} ms old, "
        f"epsilon covers {1e3 * covered_s:.0f} ms"
    )
