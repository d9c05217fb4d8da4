"""The daemon's timing model: how far its prediction of the effect state can be off, and the margin that covers it.

Headless, the supervisor's prediction of the effect state x_e = x(t + T_d) is exact. Over a link it is
not, by three timing errors (docs/timing.md, section 2), each bounded here:

* the state's time: the sample time is the stamp plus the fastest delivery ever seen
  (`conformance.AgeEstimator`), so a constant part of the delivery latency is not seen (1.7 ms measured
  in a loopback flight at 2x);
* the command's time: a command takes effect at its arrival + T_d; the daemon knows when it sent it
  (`Controller.sent`), not when the autopilot took it (1.5 ms later in the same flight);
* the tick's lateness: the command decided at tick k is held until tick k + 1, assumed tau later, and
  a tick stands for its period up to TELEMETRY_LOCK_SLACK tau late (`avoidd.daemon.metronome`).

An error dt in any of them moves a maneuver's centre c = p + r_c n(theta) by at most 2 U dt: a state
dt late is U dt along and omega_max dt in heading (r_c omega_max dt = U dt); a command switching
omega by at most 2 omega_max dt late turns the heading by 2 omega_max dt; a command held dt longer moves
the centre at |1 - s omega / omega_max| U <= 2 U. So every decision keeps its maneuver viable with the
margin m_p = 2 U (LINK_TIMING_S + TELEMETRY_LOCK_SLACK tau) to spare (`Supervisor.prediction_margin_m`),
and the next tick, whatever these errors within their bounds, finds it viable from the state as it is.
What lies beyond the bounds (a tick later than that, a link slower) is judged by eps alone, as
before: a degraded tick then, safe while the error stays below eps - U tau / 2 (`Refusals`' coverage).
"""

from __future__ import annotations

from dataclasses import dataclass

from avoidd.daemon.conformance import AgeEstimator
from avoidd.daemon.metronome import TELEMETRY_LOCK_SLACK
from avoidd.daemon.protocol import Attitude, Position
from avoidd.daemon.tick_values import Telemetry
from avoidd.daemon.wind_control import WindControl
from avoidd.vehicle import DelayLine, VehicleState, fold, predict, wrap_angle
from avoidd.wind.margins import TrackMargins

# The link's timing errors the margin covers: the state's and the command's unseen latencies together
# (3.2 ms measured in a loopback flight at 2x, on one asyncio loop; an autopilot's own latency belongs in T_d).
LINK_TIMING_S = 0.004


def timing_allowance_s(tick_s: float) -> float:
    """dt_max = LINK_TIMING_S + TELEMETRY_LOCK_SLACK tau: the timing error the margin covers."""
    return LINK_TIMING_S + TELEMETRY_LOCK_SLACK * tick_s


def prediction_margin_m(speed_m_s: float, tick_s: float, wind: TrackMargins | None = None) -> float:
    """m_p = 2 U dt_max: how far a maneuver's centre can move by a timing error within the allowance (in wind,
    U is the largest ground speed U + W_max, the track's centre moving at most twice that)."""
    return 2.0 * (speed_m_s if wind is None else wind.ground_speed_max_m_s) * timing_allowance_s(tick_s)


def carried(
    sample: VehicleState, rate_rad_s: float, line: DelayLine, t0_s: float, t1_s: float, speed_m_s: float
) -> VehicleState:
    """A sample taken at t0 carried to t1 while our commands fly the vehicle (eq. 3.22): at its measured rate
    until the next command of `line` takes effect, then each at its effect time. The sample's rate alone
    missed a command that took effect since (0.1 rad/s over 10 ms: 1 mrad, 1 m at a 1 km turn radius)."""
    _, pending = fold(line.active_rad_s, line.pending, t0_s)
    return predict(sample, rate_rad_s, pending, t0_s, t1_s, speed_m_s)


@dataclass(frozen=True)
class Measured:
    """The state at the time a tick's command goes out, and what it was measured from (`measured`)."""

    state: VehicleState
    age_s: float  # the telemetry's age at that time: since the latest receipt, or the position's sample
    delivery_lag_s: float  # what the position waited beyond the fastest delivery (`Refusals`' coverage)
    sample_times: tuple[float, float]  # (position, attitude) sample times on the service clock


def measured(
    tel: Telemetry, ages: AgeEstimator, now_s: float, speed_m_s: float, line: DelayLine, wind: WindControl | None
) -> Measured | None:
    """The state at `now_s` from the latest position and attitude (None while either is missing): the position at
    its sample time, with the attitude's heading carried to it, then `carried` over its age with `line` (our commands
    while they fly the vehicle, else an empty line: at its measured rate) at the measured speed (U when slower
    than U / 5). In wind (`wind`), the ground track (x, y, course), converted once here."""
    if tel.position is None or tel.attitude is None:
        return None
    pos: Position = tel.position.value  # type: ignore[assignment]
    att: Attitude = tel.attitude.value  # type: ignore[assignment]
    t_pos = ages.sample_time(tel.position.rx_s, pos.time_boot_ms)
    t_att = ages.sample_time(tel.attitude.rx_s, att.time_boot_ms)
    age = max(0.0, now_s - t_pos)
    if wind is not None:  # wind: the ground track at now_s
        state = wind.measured(pos, att, t_pos, t_att, now_s, speed_m_s)
    else:
        heading = wrap_angle(att.heading_rad + att.turn_rate_rad_s * (t_pos - t_att))
        speed = pos.speed_m_s if pos.speed_m_s > 0.2 * speed_m_s else speed_m_s
        state = carried(VehicleState(pos.x_m, pos.y_m, heading), att.turn_rate_rad_s, line, t_pos, t_pos + age, speed)
    age = max(now_s - tel.position.rx_s, now_s - tel.attitude.rx_s, age)
    return Measured(state, age, tel.position.rx_s - t_pos, (t_pos, t_att))


def reissued(line: DelayLine, sent_s: float, delay_s: float) -> DelayLine:
    """`line` with its last command taking effect at sent_s + T_d: when it went out, not when it was decided."""
    if not line.pending:
        return line
    t_eff, cmd = line.pending[-1]
    actual = sent_s + delay_s
    if actual == t_eff or (len(line.pending) > 1 and actual < line.pending[-2][0]):
        return line
    return DelayLine(line.active_rad_s, line.pending[:-1] + ((actual, cmd),))


SEND_LEAD_ALPHA = 0.1  # the lead follows the tick's latency over about ten ticks
SEND_LEAD_MAX_S = 0.05  # a latency above this (the loop blocked) does not move the lead


@dataclass(frozen=True)
class SendLead:
    """The tick's latency from its start to its setpoint going out, L (seconds on the service clock).

    The supervisor issues a command at t + L and predicts the effect state at t + L + T_d (docs/timing.md):
    issued at the tick's start t, it took effect L later than predicted, up to 4 ms under a 4x clock,
    r_c omega L = U L off the maneuver's centre. `lead_s` is an exponential mean of the measured L, `seen`
    how many were learnt. Immutable: `observed` returns the next estimate.
    """

    lead_s: float = 0.0
    seen: int = 0

    def observed(self, latency_s: float) -> SendLead:
        """L_n = L_{n-1} + alpha (L - L_{n-1}), alpha = max(SEND_LEAD_ALPHA, 1 / n): the lead with one latency more;
        this one if L lies outside [0, SEND_LEAD_MAX_S] (the loop blocked, or a clock that went back)."""
        if not (0.0 <= latency_s <= SEND_LEAD_MAX_S):
            return self
        seen = self.seen + 1
        alpha = max(SEND_LEAD_ALPHA, 1.0 / seen)
        return SendLead(self.lead_s + alpha * (latency_s - self.lead_s), seen)
