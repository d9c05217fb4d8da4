"""The daemon's control tick, without I/O: telemetry in, what to send out, and why.

`Controller.tick(now_s, telemetry)` is everything the service decides each
tick, as a function of the latest telemetry and the time the caller gives
it (the injectable clock lives in the shell):

1. The state when the tick's command goes out (docs/timing.md): the latest position, with the heading of
   the latest attitude, carried over their age with the unicycle at the measured speed and turn rate,
   and while commanding with our commands at their effect times (`avoidd.daemon.timing`).
2. The supervisor's decision. For ``mission: point_and_go`` it flies to the target (``route``: on the
   planner's route, `avoidd.daemon.route_mission`). For ``mission: autopilot`` the mission command is the
   vehicle's own measured turn rate: a synthetic target far ahead on the course the vehicle is turning
   onto makes the point-and-go law return exactly that rate (so `avoidd.supervisor` is used as it is);
   while the daemon has the vehicle, the target is frozen on the course the mission was flying
   (`avoidd.daemon.autopilot_mission`).
3. The phase of `avoidd.daemon.engage` (whether the daemon may command at all). It does
   not engage while something it needs is missing (`avoidd.daemon.refusals`): telemetry
   slower or older than epsilon covers, a vehicle departing from the model with on_departure
   refuse, an autopilot parameter a setpoint profile needs.
4. The rate loop and the conformance watch (`avoidd.daemon.conformance`), which
   also hears of each jump (`avoidd.daemon.jumps`): a position (or, while
   commanding, heading) sample the vehicle cannot have flown to from the last.
5. Blind (stale telemetry), the last viable maneuver open loop, its heading dead-reckoned
   from the last measured state (`avoidd.daemon.blind`), never a default.
6. Wind (a ``wind:`` section, `avoidd.daemon.wind_control`): the supervisor flies the
   wind's limits and margins, is given the ground track and sends the heading rate that
   holds its curvature; engagement is refused while no maneuver is feasible in the wind
   or no wind is known. Every line that does so is marked ``# wind``.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field, replace

from avoidd.daemon import conformance as cf
from avoidd.daemon.autopilot_mission import AutopilotTarget
from avoidd.daemon.blind import DeadReckoning
from avoidd.daemon.config import Config
from avoidd.daemon.engage import Facts, Phase, next_phase
from avoidd.daemon.jumps import JumpBounds, JumpWatch
from avoidd.daemon.protocol import Attitude, Heartbeat, Position, guided_custom_mode, is_guided, mode_name
from avoidd.daemon.refusals import Refusals
from avoidd.daemon.tick_values import Command, Sample, Telemetry, TickReport
from avoidd.daemon.timing import SendLead, measured, prediction_margin_m, reissued
from avoidd.daemon.wind_control import WindControl
from avoidd.supervisor import Decision, Mode, Supervisor
from avoidd.vehicle import DelayLine, VehicleLimits, VehicleState
from avoidd.wind.margins import TrackMargins
from avoidd.world import KnownWorld

log = logging.getLogger("avoidd.control")

__all__ = ["Command", "Controller", "Sample", "Telemetry", "TickReport"]

MODE_RETRY_S = 0.25  # a mode request not yet seen in the heartbeat is repeated this often
STOPPED_FRACTION = 0.5  # below this fraction of U the vehicle counts as stopped


@dataclass
class Controller:
    cfg: Config
    world: KnownWorld
    limits: VehicleLimits
    phase: Phase = Phase.WAITING
    phase_since_s: float = 0.0
    found_mode: int | None = None
    pilot_override: bool = False
    last_decision: Decision | None = None
    counters: dict[str, int] = field(default_factory=dict)

    def __post_init__(self) -> None:
        target = self.cfg.target if self.cfg.target is not None else (0.0, 0.0)
        self.wind = WindControl(self.cfg, self.limits) if self.cfg.wind is not None else None  # wind
        track, margins = self._track_limits()
        margin = prediction_margin_m(track.speed_m_s, self.cfg.tick_s, margins)  # the link's timing (docs/timing.md)
        self.supervisor = Supervisor(self.world, track, target, wind=margins, prediction_margin_m=margin)
        self.memory = self.supervisor.initial_state()
        self.ages = cf.AgeEstimator()
        self.rate_loop = cf.RateLoop(self.limits, enabled=self.cfg.conformance.close_rate_loop)
        self.watch = cf.ConformanceWatch(self.cfg.conformance, self.limits, self.cfg.conformance.accel_m_s2)
        self.reckoning = DeadReckoning()
        self.refusals = Refusals()  # why it does not engage (`blockers`)
        self.delivery_lag_s = 0.0  # what the latest position waited beyond the fastest delivery
        self.send_lead = SendLead()  # the tick's own latency to its setpoint (docs/timing.md)
        self.judge_turns_from_s = -math.inf  # the turn rate is judged once commands sent in COMMANDING act
        self.jumps = JumpWatch(self._jump_bounds())
        self._sample_times = (0.0, 0.0)  # (position, attitude) sample times of the last measured_state
        self.autopilot = AutopilotTarget()  # mission: autopilot's target (autopilot_mission.py)
        self.stopped = False
        self.refusing = False
        self.requested_s = -math.inf
        self.arrived = False
        sc = self.cfg.scenario
        self.arrival_radius_m = sc.arrival_radius_m if sc is not None else self.limits.turn_radius_m
        self.guided_mode = guided_custom_mode(self.cfg.autopilot.flavour, self.cfg.autopilot.type)
        # The arming rule (avoidd.daemon.arming): disarmed, nothing is commanded whatever the vehicle's mode.
        self.armed = self.cfg.arming.armed_at_start(self.cfg.mission)
        self.vehicle_armed = False
        if not self.armed:
            self.phase = Phase.DISARMED
            log.info(
                "disarmed: not commanding, whatever the vehicle's mode, until the ground station (sysid %d) arms "
                "avoidd (COMMAND_LONG MAV_CMD_COMPONENT_ARM_DISARM to component 196)",
                self.cfg.arming.gcs_sysid,
            )

    def set_armed(self, armed: bool, why: str) -> None:
        """Armed or disarmed by the ground station (or the vehicle's own disarming): the phases follow next tick."""
        if armed != self.armed:
            log.info("%s: %s", why, "may command the vehicle" if armed else "not commanding until armed again")
        self.armed = armed

    # ---------------------------------------------------------------- limits

    def set_turn_limit(self, omega_max_rad_s: float, why: str) -> None:
        """A (lower) turn-rate limit learnt from the autopilot: rebuild the supervisor around it."""
        if omega_max_rad_s >= self.limits.max_turn_rate_rad_s * (1.0 - 1e-3):  # not lower: nothing to do
            return
        log.warning(
            "turn-rate limit lowered from %.4f to %.4f rad/s (%s)",
            self.limits.max_turn_rate_rad_s,
            omega_max_rad_s,
            why,
        )
        self._rebuild(replace(self.limits, max_turn_rate_rad_s=omega_max_rad_s))

    def set_world(self, world: KnownWorld) -> None:
        """A new known world (a knowledge update, eq. 6.1): the supervisor avoids it from this tick on."""
        self.world = world
        self.supervisor = self.supervisor.with_world(world)
        self.memory = Supervisor.forget_neighbourhood(self.memory)

    def _track_limits(self) -> tuple[VehicleLimits, TrackMargins | None]:
        """The supervisor's limits: the vehicle's in calm air, the ground track's and lemma 2's margins in wind."""
        return (self.limits, None) if self.wind is None else self.wind.supervisor_limits(self.limits)

    def _rebuild(self, limits: VehicleLimits) -> None:
        self.limits = limits
        track, margins = self._track_limits()
        margin = prediction_margin_m(track.speed_m_s, self.cfg.tick_s, margins)  # in wind from U + W_max (timing.md)
        self.supervisor = replace(self.supervisor, limits=track, wind=margins, prediction_margin_m=margin)
        self.memory = Supervisor.forget_neighbourhood(self.memory)
        self.rate_loop.limits = limits
        self.watch.limits = limits
        self.jumps.bounds = self._jump_bounds()

    def _jump_bounds(self) -> JumpBounds:
        """The jumps' bounds (`conformance.jump_bounds`) at U, in wind at the largest ground speed."""
        speed = self.limits.speed_m_s if self.wind is None else self.wind.ground_speed_max_m_s(self.limits)  # wind
        return cf.jump_bounds(self.cfg.conformance, self.limits, speed)

    # ---------------------------------------------------------------- the tick

    def measured_state(self, now_s: float, tel: Telemetry) -> tuple[VehicleState, float] | None:
        """The state at `now_s` and the telemetry's age (`timing.measured`), or None; carried with our commands
        once those sent in COMMANDING act (docs/timing.md)."""
        ours = self.phase is Phase.COMMANDING and now_s >= self.judge_turns_from_s
        m = measured(tel, self.ages, now_s, self.limits.speed_m_s, self.memory.line if ours else DelayLine(), self.wind)
        if m is None:
            return None
        self.delivery_lag_s, self._sample_times = m.delivery_lag_s, m.sample_times
        return m.state, m.age_s

    def _supervise(self, now_s: float, state: VehicleState, turn_rate_rad_s: float) -> Decision:
        sup = self.supervisor
        if self.cfg.mission == "autopilot":  # the vehicle's own turn rate as point-and-go's (autopilot_mission.py)
            held = self.phase in (Phase.COMMANDING, Phase.BLIND, Phase.HANDING_BACK)
            self.autopilot, target = self.autopilot.target(held, state, self.memory.line, sup.limits, turn_rate_rad_s)
            sup = replace(sup, target=target)
        self.memory, d = sup.step(self.memory, state, now_s)
        if self.cfg.mission in ("point_and_go", "route") and not self.arrived and self.cfg.target is not None:
            tx, ty = self.cfg.target
            if math.hypot(tx - state.x_m, ty - state.y_m) <= self.arrival_radius_m:
                self.arrived = True
                log.info("target reached at (%.1f, %.1f); still supervising", state.x_m, state.y_m)
        if self.cfg.mission == "autopilot":  # frozen as a maneuver starts: what the release rule rolls out
            self.autopilot = self.autopilot.decided(d, self.memory.line, sup.limits)
        return d

    def tick(self, now_s: float, tel: Telemetry) -> tuple[Command, TickReport]:
        """One control tick at `now_s` (the service clock)."""
        fs = self.cfg.failsafe
        hb: Heartbeat | None = tel.heartbeat.value if tel.heartbeat is not None else None  # type: ignore[assignment]
        hb_fresh = tel.heartbeat is not None and now_s - tel.heartbeat.rx_s <= fs.heartbeat_timeout_s
        mode = hb.custom_mode if hb is not None else None
        if hb is not None:
            if (
                self.vehicle_armed
                and not hb.armed
                and self.armed
                and self.cfg.arming.rule_for(self.cfg.mission) == "command"
            ):
                self.set_armed(False, "the vehicle disarmed (landed?): avoidd disarmed too, arm it for the next flight")
            self.vehicle_armed = hb.armed
        guided = hb is not None and is_guided(self.cfg.autopilot.flavour, self.cfg.autopilot.type, hb.custom_mode)
        if self.wind is not None:  # wind: the latest WIND / WIND_COV, and the supervisor rebuilt if it changed
            w = tel.wind
            if self.wind.update(now_s, w.value if w else None, w.rx_s if w else None, self.limits):  # type: ignore[arg-type]
                self._rebuild(self.limits)
        t_issue = now_s + self.send_lead.lead_s  # when this tick's command goes out (docs/timing.md)
        ms = self.measured_state(t_issue, tel)
        age = ms[1] if ms is not None else math.inf
        fresh = ms is not None and age <= fs.telemetry_timeout_s
        decision = None
        state = None
        if fresh and ms is not None:
            state = ms[0]
            att: Attitude = tel.attitude.value  # type: ignore[union-attr,assignment]
            pos: Position = tel.position.value  # type: ignore[union-attr,assignment]
            mission_rate = att.turn_rate_rad_s if self.wind is None else self.wind.track_rate_rad_s  # wind
            speed = pos.speed_m_s if self.wind is None else self.wind.airspeed_m_s(pos)  # wind: through the air
            decision = self._supervise(t_issue, state, mission_rate)
            self.last_decision = decision
            lim = self.limits
            self.reckoning.measured(t_issue, state, self.memory.line, speed_m_s=lim.speed_m_s, delay_s=lim.delay_s)
            if self.phase in (Phase.COMMANDING, Phase.MONITORING):  # jumps: the heading only while commanding
                ts = self._sample_times
                for jump in self.jumps.new_samples(tel.position, tel.attitude, *ts, self.phase is Phase.COMMANDING):
                    self.watch.on_jump(now_s, jump)
            crab = cf.crab_rad(pos.vx_m_s, pos.vy_m_s, att.heading_rad, STOPPED_FRACTION * self.limits.speed_m_s)
            crab = crab if self.wind is None else None  # wind: the crab is the air mass's, in the model
            if self.phase is Phase.COMMANDING:  # our commands in effect: the turn rate is ours to check
                # (not those sent blind: the link may have lost them)
                expected = self.rate_loop.expected(now_s) if now_s >= self.judge_turns_from_s else None
                self.watch.observe(now_s, speed, att.turn_rate_rad_s, expected, crab)
                self.rate_loop.observe(now_s, att.turn_rate_rad_s)
                self._apply_conformance()
            elif self.phase is Phase.MONITORING:  # the autopilot's mission: only its speed (and track) is the model's
                self.watch.observe(now_s, speed, att.turn_rate_rad_s, None, crab)
                self._apply_conformance()
            self.stopped = speed < STOPPED_FRACTION * self.limits.speed_m_s
        avoiding = decision.mode.avoiding if decision is not None else False
        if self.phase is Phase.COMMANDING and not guided and hb_fresh:
            self.pilot_override = True  # observed with the link up: the pilot (or the autopilot) chose another mode
        if guided:
            self.pilot_override = False
        if self.wind is not None:  # wind: no maneuver feasible in it, or no wind known, is a reason not to engage
            self.refusals.block("wind", f"wind: {self.wind.refusal}" if self.wind.refusal else None)
        blockers = self.refusals.now(tel.arrivals, self.delivery_lag_s, self.limits, self.watch, fs)
        facts = Facts(
            heartbeat_fresh=hb_fresh,
            telemetry_fresh=fresh,
            guided=guided,
            mode=mode,
            found_mode=self.found_mode,
            avoiding=avoiding,
            may_engage=not blockers or self.phase.commanding,
            pilot_override=self.pilot_override,
            phase_age_s=now_s - self.phase_since_s,
            takeover_timeout_s=fs.takeover_timeout_s,
            armed=self.armed,
        )
        was_commanding = self.phase.commanding
        new, event = next_phase(self.cfg.mission, self.phase, facts)
        set_mode = None
        if event is not None and (new is not self.phase or event == "timeout"):
            set_mode = self._enter(new, event, now_s, mode, guided)
            if set_mode is not None:
                self.requested_s = now_s
        elif self._retry_due(now_s, guided):
            # A mode request may be lost, or refused (PX4 wants setpoints streaming first): ask again,
            # for at most takeover_timeout_s (then READY waits for the pilot, TAKING_OVER gives up).
            set_mode = self.guided_mode if self.phase is not Phase.HANDING_BACK else self.found_mode
            self.requested_s = now_s
        cmd_rate: float | None = None
        if decision is not None and decision.degraded and self.stopped:
            # The vehicle stands still (its own failsafe stopped it, say after a link outage) where no
            # maneuver is viable: setting off at U would break the invariant. Refuse, and say so.
            if not self.refusing:
                log.error("no avoidance maneuver is viable from where the vehicle stopped: not setting off")
            self.refusing = True
            blockers += ("no avoidance maneuver is viable from where the vehicle stopped",)
            return Command(None, math.nan, set_mode), self._report(decision, state, age, event, None, blockers, mode)
        self.refusing = False
        px4 = self.cfg.autopilot.flavour.value == "px4"
        asking = (
            self.phase is Phase.READY
            and not guided
            and not self.pilot_override
            and now_s - self.phase_since_s <= fs.takeover_timeout_s
        )  # point_and_go asking for OFFBOARD at the start
        if self.phase.commanding and guided or (px4 and (self.phase is Phase.TAKING_OVER or asking)):
            # PX4 only enters OFFBOARD while setpoints already stream, so it gets them while taking over
            # (it does not act on them before it is in OFFBOARD).
            cmd_rate = self._command(decision, now_s)
            if not guided:
                self.counters["prestream"] = self.counters.get("prestream", 0) + 1
        elif event == "disarmed" and was_commanding and guided:
            cmd_rate = 0.0  # disarmed in flight: the last setpoint flies straight on, as on a stop
        heading = state.heading_rad if state is not None else math.nan
        if cmd_rate is not None and state is None:  # blind: where the maneuver has taken the vehicle since
            reckoned = self.reckoning.heading_rad(now_s, self._blind_rate_rad_s())
            heading = reckoned if reckoned is not None else math.nan
            cmd_rate = cmd_rate if reckoned is not None else None  # never a default heading
        if self.wind is not None and not math.isnan(heading):  # wind: the setpoint's frame is the nose's
            heading = self.wind.nose_heading_rad(now_s)
        report = self._report(decision, state, age, event, cmd_rate, blockers, mode)
        return Command(cmd_rate, heading, set_mode), report

    def sent(self, tick_s: float, sent_s: float) -> None:
        """The setpoint of the tick at `tick_s` went out at `sent_s`: it acts from sent_s + T_d (docs/timing.md)."""
        self.send_lead = self.send_lead.observed(sent_s - tick_s)  # the tick's latency learnt
        self.memory = self.memory._replace(line=reissued(self.memory.line, sent_s, self.limits.delay_s))

    def _report(self, d: Decision | None, state: VehicleState | None, age: float, event: str | None,
                cmd_rate: float | None, blockers: tuple[str, ...], mode: int | None) -> TickReport:  # fmt: skip
        ap = self.cfg.autopilot
        name = mode_name(ap.flavour, ap.type, mode)
        eps, departed = self.limits.tolerance_m, self.watch.departed
        return TickReport(self.phase, d, state, age, event, cmd_rate, blockers, eps, departed, name)

    def _retry_due(self, now_s: float, guided: bool) -> bool:
        if self.phase not in (Phase.READY, Phase.TAKING_OVER, Phase.HANDING_BACK):
            return False
        if self.phase is Phase.READY and (guided or self.pilot_override or self._wind_refuses()):
            return False
        if self.phase is Phase.HANDING_BACK and self.found_mode is None:
            return False
        age = now_s - self.phase_since_s
        return age <= self.cfg.failsafe.takeover_timeout_s and now_s - self.requested_s >= MODE_RETRY_S

    def _command(self, d: Decision | None, now_s: float) -> float:
        """The turn rate to send: the supervisor's, or blind the full turn of the maneuver still viable."""
        w, u = self.limits.max_turn_rate_rad_s, self.limits.speed_m_s
        if d is None or self.phase is Phase.BLIND:
            desired = self._blind_rate_rad_s()
            if self.wind is not None:  # wind: the heading rate that flies the maneuver's ground circle blind
                blind = self.wind.blind_heading_rate(math.copysign(1.0, desired), now_s, u)
                desired = desired if blind is None else max(-w, min(w, blind))
        elif self.wind is not None:  # wind: the heading rate that holds the supervisor's curvature (W1)
            desired = max(-w, min(w, self.wind.heading_rate(d.omega_cmd_rad_s, d.effect_state, now_s, u)))
        else:
            desired = d.omega_cmd_rad_s
        return self.rate_loop.command(desired, now_s)

    def _blind_rate_rad_s(self) -> float:
        """The full turn of the maneuver still viable at the last decision (left unless the left one failed)."""
        last = self.last_decision
        side = -1.0 if last is not None and last.mode in (Mode.FAIL_LEFT, Mode.AVOID_RIGHT) else 1.0
        return side * self.limits.max_turn_rate_rad_s

    def _wind_refuses(self) -> bool:
        """Wind: no maneuver is feasible in it, or no wind is known: never engage (logged by the wind's parts)."""
        return self.wind is not None and bool(self.wind.refusal)

    def _enter(self, new: Phase, event: str, now_s: float, mode: int | None, guided: bool) -> int | None:
        old = self.phase
        self.phase, self.phase_since_s = new, now_s
        self.counters[event] = self.counters.get(event, 0) + 1
        # the link lost, or the vehicle taken from the daemon: a warning (stale telemetry before engaging is not)
        alarming = event == "heartbeat_lost" or (
            event in ("telemetry_stale", "not_guided", "other_mode") and (old.commanding or old is Phase.TAKING_OVER)
        )
        level = logging.WARNING if alarming else logging.INFO
        ap = self.cfg.autopilot
        log.log(level, "phase %s -> %s (%s; vehicle mode %s)", old.value, new.value, event,
                mode_name(ap.flavour, ap.type, mode))  # fmt: skip
        if new is Phase.COMMANDING:
            self.judge_turns_from_s = now_s + self.limits.delay_s + 7.0 * self.limits.step_s
        if new is Phase.READY and not guided and not self.pilot_override and not self._wind_refuses():
            return self.guided_mode
        if new is Phase.TAKING_OVER:
            if mode is not None and mode != self.guided_mode:
                self.found_mode = mode
            return self.guided_mode
        if new is Phase.HANDING_BACK:
            return self.found_mode
        if new is Phase.PILOT:
            log.warning(
                "the vehicle left %s (now %s): not commanding until it is given back",
                mode_name(ap.flavour, ap.type, self.guided_mode),
                mode_name(ap.flavour, ap.type, mode),
            )
        return None

    def _apply_conformance(self) -> None:
        """The supervisor's epsilon follows the watch's (`ConformanceWatch.rebuild_tolerance_m`)."""
        eps = self.watch.rebuild_tolerance_m()
        if eps is not None:
            self._rebuild(replace(self.limits, tolerance_m=eps))
