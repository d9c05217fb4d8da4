"""What the daemon learns from the autopilot and asks of it: its parameters and the rates of its streams.

`Tuning` holds the parameters read (`avoidd.daemon.params.TurnParams`: the turn-rate limit, the
acceleration limit, ArduPilot's SCHED_LOOP_RATE, ArduPlane's GUIDED_P), the plane's setpoint
geometry (`avoidd.daemon.fixed_wing.FixedWing`) and the stream requests
(`avoidd.daemon.streams.StreamRates`). It applies them to the controller: a lower turn-rate limit,
the acceleration limit the speed is judged by, and a refusal to engage while the heading profile
has no GUIDED_P (or one that cannot bank to omega_max). Frames to send and messages to say go out
through the two callbacks it is given. No I/O of its own.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from dataclasses import replace

from avoidd.clock import Clock
from avoidd.daemon.announce import WARNING, Say
from avoidd.daemon.config import Config
from avoidd.daemon.control import Controller
from avoidd.daemon.errors import ServiceError
from avoidd.daemon.fixed_wing import FixedWing
from avoidd.daemon.params import TurnParams
from avoidd.daemon.protocol import Connection
from avoidd.daemon.setpoints import fixed_wing
from avoidd.daemon.streams import MESSAGE_NAMES, StreamRates
from avoidd.daemon.wind_source import wind_streams
from avoidd.vehicle import VehicleLimits

log = logging.getLogger("avoidd.service")

MAV_CMD_SET_MESSAGE_INTERVAL = 511
PARAM_TIMEOUT_S = 10.0  # how long the turn-limit parameters may take to come, on the service's clock


class Tuning:
    """The autopilot's parameters and streams, as far as the daemon has learnt them."""

    def __init__(self, cfg: Config, conn: Connection, send: Callable[[bytes], None], say: Callable[[Say], None]):
        ap = cfg.autopilot
        self.cfg, self.conn, self.send, self.say = cfg, conn, send, say
        self.plane: FixedWing = fixed_wing(cfg)
        self.params = TurnParams(ap.flavour.value, ap.type.value, self.plane.turn_efficiency)
        wind = wind_streams(cfg.wind, ap.flavour.value)  # WIND / WIND_COV, if the wind's source is the autopilot
        wanted_hz = max(10.0, cfg.rates.tick_hz)
        self.streams = StreamRates(ap.flavour.value, ap.type.value, cfg.position_source, wanted_hz, wind)
        self._said_granted: set[tuple[int, float]] = set()

    def turn_limit(self) -> tuple[float, str] | None:
        return self.params.turn_limit(self.cfg.vehicle_config().speed_m_s)

    async def limits(self, clock: Clock) -> VehicleLimits:
        """The vehicle's limits once the turn-rate limit is known: the configuration's, or (from_autopilot) from
        the autopilot's parameters, awaited PARAM_TIMEOUT_S on the service's clock (simulated seconds under
        --speedup, not asyncio's); a ServiceError naming them if they never come."""
        if self.cfg.vehicle_config().max_turn_rate_rad_s is not None:
            return self.cfg.limits()
        deadline = clock.now_s() + PARAM_TIMEOUT_S
        while (found := self.turn_limit()) is None:
            if clock.now_s() > deadline:
                names = ", ".join(self.params.wanted) or "(none for this vehicle)"
                raise ServiceError(
                    f"vehicle.max_turn_rate_rad_s is from_autopilot but the autopilot never sent {names}"
                )
            await clock.sleep(0.05)
        log.info("turn-rate limit %.4f rad/s (%s)", *found)
        return self.cfg.limits(found[0])

    def on_param(self, name: str, value: float, controller: Controller | None, now_s: float) -> None:
        if not self.params.offer(name, value):
            return
        log.info("parameter %s = %g", name, value)
        if name == "SCHED_LOOP_RATE" and self.streams.on_loop_rate(value):
            self._request_streams(f"SCHED_LOOP_RATE {value:g}", now_s)
        if name == "GUIDED_P" and self.cfg.setpoint.guided_p is None:
            self.plane = replace(self.plane, guided_p_cdeg_rad=value)
        if controller is not None:
            self.apply(controller)

    def on_ack(self, result: int, now_s: float) -> None:
        """A COMMAND_ACK of SET_MESSAGE_INTERVAL: a refused stream is asked again at the next rate down."""
        retry = self.streams.on_ack(result, now_s)
        if retry is not None:
            log.warning("%s", retry.why)
            name = MESSAGE_NAMES.get(retry.msg_id, str(retry.msg_id))
            text = f"{name} refused, asking {retry.rate_hz:g} Hz" if retry.rate_hz else f"{name} refused"
            self.say(Say(WARNING, "streams", text))
            if retry.rate_hz is not None:  # (already outstanding in the streams' list)
                self.send(self.conn.message_interval_bytes(retry.msg_id, retry.rate_hz))
        for msg, hz in self.streams.granted_hz.items():
            if msg in self.streams.fast and (msg, hz) not in self._said_granted:
                self._said_granted.add((msg, hz))
                below = hz < 0.99 * self.cfg.rates.tick_hz
                log.info(
                    "%s granted at %g Hz%s", MESSAGE_NAMES.get(msg, str(msg)), hz,
                    f", below tick_hz {self.cfg.rates.tick_hz:g}: the ticks between positions fly the model's "
                    "prediction" if below else "",
                )  # fmt: skip

    def _request_streams(self, why: str, now_s: float) -> None:
        rates = ", ".join(f"{MESSAGE_NAMES.get(m, m)} {hz:g} Hz" for m, hz in self.streams.rates_hz.items())
        log.info("asking for %s (%s)", rates, why)
        for msg, hz in self.streams.requests(now_s):
            self.send(self.conn.message_interval_bytes(msg, hz))

    def apply(self, c: Controller) -> None:
        """The parameters known so far, applied: the turn limit, the acceleration limit, the heading profile's."""
        found = self.turn_limit()
        if found is not None:
            c.set_turn_limit(*found)
        if self.cfg.conformance.accel_m_s2 is None:
            c.watch.accel_m_s2 = self.params.accel_m_s2()
        if self.cfg.setpoint.profile == "heading":
            lim = c.limits
            c.refusals.block("guided_p", self.plane.heading_profile_problem(lim.speed_m_s, lim.max_turn_rate_rad_s))
