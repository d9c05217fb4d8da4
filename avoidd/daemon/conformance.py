"""Real vehicles are not unicycles: the telemetry's age, the rate loop, and the conformance watch.

* `AgeEstimator`: when a sample was taken, on the service clock. The vehicle
  stamps it (time_boot_ms); the smallest observed (receive time - stamp) is
  the link's fastest delivery, so stamp + that offset is the sample's time
  and what a message waited beyond it is measured, not assumed.
* `RateLoop`: closes the loop on the measured heading rate. A copter turns
  its yaw-rate setpoint about the tilted thrust axis (omega / cos(tilt)); a
  vehicle at its acceleration limit turns less than asked. The loop
  estimates the ratio g = measured / sent while the command is steady and
  neither it nor the vehicle is at omega_max, and sends desired / g, never
  more than omega_max, so the vehicle turns as the supervisor assumes.
* `TURN_LIMIT_PARAMS`: the autopilot's parameters that bound omega_max, read over
  MAVLink: an acceleration limit a_max gives omega_max <= a_max / U (WPNAV_ACCEL,
  MPC_ACC_HOR), a bank limit phi_max gives g tan(phi_max) / U (ROLL_LIMIT_DEG,
  FW_R_LIM; times the plane's turn efficiency, `avoidd.daemon.params`), a yaw-rate
  limit bounds it directly.
* `ConformanceWatch`: speed (against what the vehicle can reach under its
  acceleration limit) and turn rate against the model, averaged over a window.
  Past the configured bounds it widens the tolerance epsilon by the turn-radius
  error that departure implies, or refuses to engage, and says so; once the
  vehicle conforms again (with hysteresis) epsilon returns to its configured
  value with a stated time constant (docs/conformance.md). A jump
  (`avoidd.daemon.jumps`: a sample the vehicle cannot have flown to) is a
  departure for a window too, widening epsilon by the distance it moves the
  maneuver circles' centres (docs/link.md).
"""

from __future__ import annotations

import collections
import logging
import math
from collections.abc import Callable
from dataclasses import dataclass, field

from avoidd.daemon.config import Conformance
from avoidd.daemon.jumps import Jump, JumpBounds
from avoidd.vehicle import VehicleLimits

log = logging.getLogger("avoidd.conformance")

GRAVITY_M_S2 = 9.80665
# (autopilot, type) -> the parameter bounding the turn rate, and omega_max(value, U).
TURN_LIMIT_PARAMS: dict[tuple[str, str], tuple[tuple[str, Callable[[float, float], float]], ...]] = {
    ("ardupilot", "copter"): (
        ("WPNAV_ACCEL", lambda v, u: v / 100.0 / u),
        ("ATC_RATE_Y_MAX", lambda v, u: math.radians(v)),
    ),
    ("px4", "copter"): (("MPC_ACC_HOR", lambda v, u: v / u), ("MC_YAWRATE_MAX", lambda v, u: math.radians(v))),
    ("ardupilot", "rover"): (("ATC_ACCEL_MAX", lambda v, u: v / u), ("ACRO_TURN_RATE", lambda v, u: math.radians(v))),
    ("px4", "rover"): (("RO_ACCEL_LIM", lambda v, u: v / u), ("RO_YAW_RATE_LIM", lambda v, u: math.radians(v))),
    ("ardupilot", "plane"): (("ROLL_LIMIT_DEG", lambda v, u: GRAVITY_M_S2 * math.tan(math.radians(v)) / u),),
    ("px4", "plane"): (("FW_R_LIM", lambda v, u: GRAVITY_M_S2 * math.tan(math.radians(v)) / u),),
}

CLOCK_LEAK = 0.01  # s/s: the offset estimate follows a vehicle clock up to 1 % slow
OFFSET_RESET_S = 2.0  # a larger jump is a restarted vehicle or a clock that is not ours
GAIN_RANGE = (0.5, 2.0)
GAIN_ALPHA = 0.05
MAX_OVERDRIVE = 1.0  # the rate loop never asks for more than omega_max (1.5 let it ask 0.331 of a 0.3 rad/s vehicle)
LEARN_BAND = (0.3, 0.95)  # the loop learns only from commands and turn rates within this band of omega_max
LEARN_SETTLE_S = 1.0  # ... held this long (the yaw and roll responses, overshoot included, settle within it)
EPS_REBUILD_FRACTION = 0.05  # a narrowing margin rebuilds the supervisor in steps of this fraction of eps
EPS_SNAP_FRACTION = 0.01  # within this fraction of eps, a returning margin is back
JUMP_REPORT_S = 10.0  # after a jump is logged, further ones are counted and summed up this long after
# jumps: a vehicle's heading may turn up to 1.5 omega_max (tilt coupling 1.15, yaw overshoot up to 26 % in the
# SITL log) although the rate loop never asks for more than omega_max
JUMP_TURN_FACTOR = 1.5


@dataclass
class AgeEstimator:
    offset_s: float | None = None
    last_rx_s: float = 0.0
    last_boot_s: float = 0.0

    def sample_time(self, rx_s: float, time_boot_ms: int) -> float:
        """The service-clock time at which a sample stamped `time_boot_ms` was taken."""
        boot = time_boot_ms * 1e-3
        off = rx_s - boot
        if (
            self.offset_s is None
            or boot < self.last_boot_s - 1.0
            or off - self.offset_s > OFFSET_RESET_S
            or off < self.offset_s - OFFSET_RESET_S
        ):
            self.offset_s = off
        else:
            leak = CLOCK_LEAK * max(0.0, rx_s - self.last_rx_s)
            self.offset_s = min(off, self.offset_s + leak)
        self.last_rx_s, self.last_boot_s = max(self.last_rx_s, rx_s), boot
        return min(rx_s, boot + self.offset_s)


@dataclass
class RateLoop:
    limits: VehicleLimits
    enabled: bool = True
    gain: float = 1.0
    history: collections.deque[tuple[float, float, float]] = field(
        default_factory=lambda: collections.deque(maxlen=512)
    )  # (time, desired, sent)
    measured: collections.deque[tuple[float, float]] = field(
        default_factory=lambda: collections.deque(maxlen=128)
    )  # (time, measured turn rate)
    _now_s: float = 0.0

    def command(self, desired_rad_s: float, now_s: float | None = None) -> float:
        """The rate to send so that the vehicle turns at `desired_rad_s`: desired / gain, within +-omega_max."""
        t = self._now_s if now_s is None else now_s
        w = MAX_OVERDRIVE * self.limits.max_turn_rate_rad_s
        sent = desired_rad_s / self.gain if self.enabled else desired_rad_s
        sent = max(-w, min(w, sent))
        self.history.append((t, desired_rad_s, sent))
        return sent

    def _in_effect(self, now_s: float, settle_s: float = 0.0) -> tuple[float, float, bool] | None:
        """(desired, sent, steady) of the command acting now: issued T_d + 2 tau ago.

        Steady: the last 5 commands before then, and every one of the `settle_s` before them, within 10 %.
        """
        t_eff = now_s - self.limits.delay_s - 2.0 * self.limits.step_s
        window: list[tuple[float, float]] = []
        for t, d, s in reversed(self.history):
            if t <= t_eff + 1e-9:
                if len(window) >= 5 and t < t_eff - settle_s:
                    break
                window.append((d, s))
        if not window:
            return None
        d0, s0 = window[0]
        steady = len(window) >= 5 and all(abs(s - s0) <= 0.1 * abs(s0) + 1e-9 for _, s in window)
        covered = not self.history or self.history[0][0] <= t_eff - settle_s  # the settle time is all there
        return d0, s0, steady and covered

    def _settled(self, now_s: float) -> bool:
        """The measured turn rate of the last LEARN_SETTLE_S / 2 within 10 % of its mean: no transient, no overshoot."""
        recent = [m for t, m in self.measured if t >= now_s - 0.5 * LEARN_SETTLE_S]
        if len(recent) < 5:
            return False
        mean = sum(recent) / len(recent)
        return all(abs(m - mean) <= 0.1 * abs(mean) + 1e-9 for m in recent)

    def expected(self, now_s: float) -> float | None:
        """The turn rate the vehicle should show now (the desired rate of a steady command in effect), or None."""
        self._now_s = now_s
        e = self._in_effect(now_s)
        return None if e is None or not e[2] else e[0]

    def observe(self, now_s: float, measured_rad_s: float) -> None:
        """Learn g = measured / sent from a steady command in effect, if neither it nor the vehicle is at a limit.

        A vehicle at its own limit turns at that limit whatever is sent beyond it, so measured / sent there
        is below 1 and learning it winds the loop up (a gain below 1 learnt while the vehicle saturated asked
        for 1.5 omega_max). Nor does a transient: the command must have held LEARN_SETTLE_S and the measured
        rate half of it (a copter's yaw overshoots 14 to 26 % 0.6 s after a step: learnt, it taught a gain of
        1.46 where 1.15 was true, and the copter under-turned its maneuver into the obstacle).
        Samples count when |sent| and |measured| are within LEARN_BAND of omega_max; and,
        up to the loop's own limit (|sent| = omega_max), when the vehicle turns faster than sent: no limit of
        the vehicle's is below what it was sent then, and the gain it gives (above 1) only lowers what is sent.
        """
        self._now_s = now_s
        self.measured.append((now_s, measured_rad_s))
        e = self._in_effect(now_s, LEARN_SETTLE_S)
        if e is None or not self.enabled or not self._settled(now_s):
            return
        _, sent, steady = e
        w = self.limits.max_turn_rate_rad_s
        lo, hi = LEARN_BAND[0] * w, LEARN_BAND[1] * w
        ratio = measured_rad_s / sent if sent != 0.0 else math.nan
        in_band = abs(sent) <= hi and abs(measured_rad_s) <= hi
        faster = ratio > 1.0  # turning faster than sent: no limit of the vehicle's below what was sent
        if steady and abs(sent) > lo and (in_band or faster) and math.isfinite(ratio) and ratio > 0.0:
            g = self.gain + GAIN_ALPHA * (ratio - self.gain)
            self.gain = max(GAIN_RANGE[0], min(GAIN_RANGE[1], g))


def crab_rad(vx_m_s: float, vy_m_s: float, heading_rad: float, min_speed_m_s: float) -> float | None:
    """The angle from the heading to the ground track, wrapped; None below `min_speed_m_s` (no track to speak of)."""
    if math.hypot(vx_m_s, vy_m_s) < min_speed_m_s:
        return None
    return math.remainder(math.atan2(vy_m_s, vx_m_s) - heading_rad, 2.0 * math.pi)


@dataclass
class ConformanceWatch:
    """Speed and turn rate against the model (docs/conformance.md); the margin epsilon it widens and returns.

    Deviations are means over `window_s` (first-order, a = dt / window_s): the speed's
    |v - v_reach| / U, where v_reach is the speed the vehicle can have reached under its
    acceleration limit (it starts at the measured speed and moves towards U at `accel_m_s2`), and
    the turn rate's |omega - omega_expected| / omega_max. The vehicle departs when either passes its
    tolerance and conforms again when both are below `recover_below` times theirs (hysteresis).
    While it departs (on_departure: widen) epsilon grows to eps_0 + min(1, dev) r_c and never
    shrinks; once it conforms again epsilon returns to eps_0 as eps_0 + (eps - eps_0) exp(-t / T),
    T = recover_time_constant_s, and is eps_0 again within 1 %. Both ways are logged.
    """

    cfg: Conformance
    limits: VehicleLimits
    accel_m_s2: float | None = None  # the vehicle's acceleration limit; None: U omega_max
    speed_dev: float = 0.0
    turn_dev: float = 0.0
    crab_dev: float = 0.0  # rad: the mean angle from the heading to the ground track
    departed: bool = False
    reason: str = ""
    _last_s: float | None = None
    _eps0: float | None = None
    _eps: float | None = None
    _v_reach: float = 0.0
    jumps: int = 0
    _jump_until_s: float = -math.inf
    _jump_shift_m: float = 0.0
    _jump_logged_s: float = -math.inf
    _jumps_unlogged: int = 0

    def observe(
        self,
        now_s: float,
        speed_m_s: float,
        turn_rate_rad_s: float,
        expected_rad_s: float | None,
        crab_rad: float | None = None,
    ) -> None:
        """One sample; `crab_rad` the angle from the heading to the ground track (None: too slow to tell)."""
        if self._eps0 is None:
            self._eps0 = self._eps = self.limits.tolerance_m
        u = self.limits.speed_m_s
        gap = math.inf if self._last_s is None else max(0.0, now_s - self._last_s)
        self._last_s = now_s
        if gap > self.cfg.window_s:  # the first sample, or after a gap: reachable from where it is
            self._v_reach, dt = speed_m_s, 0.0
        else:
            dt = gap
            step = self.accel_limit_m_s2() * dt
            self._v_reach += max(-step, min(step, u - self._v_reach))
        a = min(1.0, dt / self.cfg.window_s)
        self.speed_dev += a * (abs(speed_m_s - self._v_reach) / u - self.speed_dev)
        if expected_rad_s is not None:
            err = abs(turn_rate_rad_s - expected_rad_s) / self.limits.max_turn_rate_rad_s
            self.turn_dev += a * (err - self.turn_dev)
        if crab_rad is not None:  # the unicycle flies along its heading: a crab moves the circles' centres by r_c x it
            self.crab_dev += a * (abs(crab_rad) - self.crab_dev)
        self._judge(now_s)
        self._margin(dt)

    def accel_limit_m_s2(self) -> float:
        a = self.accel_m_s2
        return a if a is not None and a > 0.0 else self.limits.speed_m_s * self.limits.max_turn_rate_rad_s

    def _judge(self, now_s: float) -> None:
        c = self.cfg
        jumped = now_s < self._jump_until_s  # a jump is a departure for window_s (docs/link.md)
        devs = (
            (self.speed_dev, c.speed_tolerance),
            (self.turn_dev, c.turn_rate_tolerance),
            (self.crab_dev, c.crab_tolerance_rad),
        )
        over = any(d > tol for d, tol in devs) or jumped
        under = all(d < c.recover_below * tol for d, tol in devs) and not jumped
        departed = over if not self.departed else not under
        if departed == self.departed:
            return
        self.reason = (
            f"speed off by {100 * self.speed_dev:.0f} %, turn rate off by {100 * self.turn_dev:.0f} % of omega_max"
            + (f", track {math.degrees(self.crab_dev):.0f} deg off the heading" if self.crab_dev > 0.01 else "")
        )
        self.departed = departed
        if not departed:
            self._jump_shift_m = 0.0  # a later departure widens by its own measure, not an old jump's
        if departed:
            action = "refusing to engage" if c.on_departure == "refuse" else "widening the margin"
            log.warning("vehicle departs from the model (%s): %s", self.reason, action)
        elif self._eps is not None and self._eps0 is not None and self._eps > self._eps0:
            log.info(
                "vehicle conforms to the model again (%s): the margin returns from %.2f to %.2f m "
                "(time constant %g s)", self.reason, self._eps, self._eps0, c.recover_time_constant_s,
            )  # fmt: skip
        else:
            log.info("vehicle conforms to the model again (%s)", self.reason)

    def _margin(self, dt_s: float) -> None:
        """Widen epsilon while departing (on_departure: widen); return it to eps_0 once conforming."""
        eps0, eps = self._eps0, self._eps
        assert eps0 is not None and eps is not None
        if self.departed and self.cfg.on_departure == "widen":
            rc = self.limits.turn_radius_m
            dev = self.speed_dev + self.turn_dev + self.crab_dev
            self._eps = max(eps, eps0 + min(1.0, dev) * rc, eps0 + min(rc, self._jump_shift_m))
        elif not self.departed and eps > eps0:
            eps = eps0 + (eps - eps0) * math.exp(-dt_s / self.cfg.recover_time_constant_s)
            if eps - eps0 <= EPS_SNAP_FRACTION * eps0:
                eps = eps0
                log.info("the margin is back at the configured %.2f m", eps0)
            self._eps = eps

    def on_jump(self, now_s: float, jump: Jump) -> None:
        """A jump is a departure for window_s: epsilon widened by its centre shift (tolerance_m), or refusal."""
        self.jumps += 1
        self._jump_until_s = now_s + self.cfg.window_s
        self._jump_shift_m = max(self._jump_shift_m, jump.centre_shift_m)
        self.departed, self.reason = True, jump.describe()
        if self._eps0 is not None:
            self._margin(0.0)  # widened at once, not at the next sample
        if now_s - self._jump_logged_s < JUMP_REPORT_S:
            self._jumps_unlogged += 1
            return
        action = "refusing to engage" if self.cfg.on_departure == "refuse" else "widening the margin"
        more = f"; {self._jumps_unlogged} more jumps since the last report" if self._jumps_unlogged else ""
        log.warning("vehicle departs from the model: %s%s: %s", jump.describe(), more, action)
        self._jump_logged_s, self._jumps_unlogged = now_s, 0

    @property
    def may_engage(self) -> bool:
        return not (self.departed and self.cfg.on_departure == "refuse")

    @property
    def configured_m(self) -> float:
        """eps_0: the tolerance the watch started from."""
        return self._eps0 if self._eps0 is not None else self.limits.tolerance_m

    def tolerance_m(self) -> float:
        """epsilon now: eps_0, widened while the vehicle departs (at most by r_c), returning once it conforms."""
        return self._eps if self._eps is not None else self.limits.tolerance_m

    def rebuild_tolerance_m(self) -> float | None:
        """The epsilon to rebuild the supervisor with, or None: the watch's, once it is 10 % above the one flown
        (widened), or it has returned by EPS_REBUILD_FRACTION eps_0 or to eps_0 (narrowing keeps every viable
        maneuver viable: its centre stays r_c + eps_0 < r_c + eps away)."""
        eps, now_eps, eps0 = self.tolerance_m(), self.limits.tolerance_m, self.configured_m
        if eps > now_eps * 1.1:
            log.warning(
                "vehicle departs from the unicycle model (%s): tolerance widened from %.2f to %.2f m",
                self.reason,
                now_eps,
                eps,
            )
            return eps
        if eps < now_eps and (now_eps - eps >= EPS_REBUILD_FRACTION * eps0 or eps <= eps0):
            log.debug("tolerance returning: %.2f -> %.2f m (configured %.2f m)", now_eps, eps, eps0)
            return eps
        return None


def jump_bounds(c: Conformance, lim: VehicleLimits, speed_m_s: float) -> JumpBounds:
    """U_max = U (1 + speed tolerance), omega_bound = 1.5 omega_max (1 + turn-rate tolerance) (docs/link.md), with
    `speed_m_s` U (in wind the largest ground speed)."""
    return JumpBounds(
        speed_m_s * (1.0 + c.speed_tolerance),
        JUMP_TURN_FACTOR * lim.max_turn_rate_rad_s * (1.0 + c.turn_rate_tolerance),
        c.position_noise_m, c.heading_noise_rad, lim.turn_radius_m,
    )  # fmt: skip
