"""When the daemon may command the vehicle: its phases and their one transition table.

The daemon never fights the pilot and never commands outside GUIDED (PX4:
OFFBOARD). Each tick the service observes a few facts (`Facts`); the table
below, read top to bottom per phase, names the first event whose guard holds
and the phase it leads to. An event a phase has no row for leaves the phase
as it is: these are observations of the vehicle, not requests, so there is
nothing to refuse (unlike the supervisor's table, where a missing row is an
error).

Both missions start DISARMED unless the arming rule arms them at the start
(``arming.rule``, `avoidd.daemon.arming`, docs/arming.md): ``command`` (the
default for point_and_go) waits for the ground station's
MAV_CMD_COMPONENT_ARM_DISARM to avoidd's own component, since ArduPilot users
take GUIDED for "fly here" and GUIDED alone must not hand avoidd the vehicle;
``auto`` (the default for autopilot, which only ever takes over to avoid) is
armed from the start. Disarming is the first row of every phase: point_and_go
stops commanding at once (DISARMED), autopilot hands the mode it found back
first (HANDING_BACK, then MONITORING, then DISARMED).

``point_and_go``: DISARMED -> WAITING once armed -> READY (asks for GUIDED once, unless the pilot
took the vehicle) -> COMMANDING; the pilot selecting any other mode -> PILOT
at once; stale telemetry -> BLIND (the last viable maneuver circle, open
loop); heartbeat loss -> WAITING.

``autopilot``: WAITING -> MONITORING (the vehicle flies its own mission; the
supervisor watches with the vehicle's own turn rate as the mission command)
-> TAKING_OVER when a maneuver must start (asks for GUIDED, remembering the
mode it found) -> COMMANDING -> HANDING_BACK when the maneuver has ended
(asks for the mode it found) -> MONITORING.

>>> f = Facts(heartbeat_fresh=True, telemetry_fresh=True, guided=False, mode=3, found_mode=3,
...           avoiding=True, may_engage=True, pilot_override=False, phase_age_s=0.0, takeover_timeout_s=3.0,
...           armed=True)
>>> next_phase("autopilot", Phase.MONITORING, f)
(<Phase.TAKING_OVER: 'taking_over'>, 'maneuver')
>>> next_phase("autopilot", Phase.TAKING_OVER, replace(f, guided=True, mode=4))
(<Phase.COMMANDING: 'commanding'>, 'guided')
>>> next_phase("point_and_go", Phase.DISARMED, replace(f, guided=True, mode=4, armed=False))  # GUIDED alone
(<Phase.DISARMED: 'disarmed'>, None)
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, replace
from enum import StrEnum
from types import MappingProxyType

__all__ = ["TABLES", "Facts", "Phase", "next_phase", "replace"]


class Phase(StrEnum):
    DISARMED = "disarmed"  # not armed by the arming rule: never commanding, whatever the vehicle's mode
    WAITING = "waiting"  # no heartbeat or no fresh telemetry: not commanding
    READY = "ready"  # point_and_go: telemetry fresh, waiting for GUIDED
    MONITORING = "monitoring"  # autopilot: the vehicle flies its mission, the supervisor watches
    TAKING_OVER = "taking_over"  # autopilot: GUIDED requested for a maneuver
    COMMANDING = "commanding"  # in GUIDED, setpoints streamed
    BLIND = "blind"  # in GUIDED, telemetry stale: the last viable maneuver, open loop
    HANDING_BACK = "handing_back"  # autopilot: the mode it found requested back
    PILOT = "pilot"  # the pilot chose another mode: hands off until they give it back

    @property
    def commanding(self) -> bool:
        """Phases in which setpoints are streamed (only while the vehicle reports GUIDED)."""
        return self in (Phase.COMMANDING, Phase.BLIND, Phase.HANDING_BACK)


@dataclass(frozen=True, slots=True)
class Facts:
    heartbeat_fresh: bool
    telemetry_fresh: bool
    guided: bool
    mode: int | None
    found_mode: int | None
    avoiding: bool
    may_engage: bool
    pilot_override: bool
    phase_age_s: float
    takeover_timeout_s: float
    armed: bool  # the arming rule lets avoidd command (armed at the start, or by the ground station)


GUARDS: Mapping[str, Callable[[Facts], bool]] = MappingProxyType(
    {
        "heartbeat_lost": lambda f: not f.heartbeat_fresh,
        "telemetry_stale": lambda f: not f.telemetry_fresh,
        "link_up": lambda f: f.heartbeat_fresh and f.telemetry_fresh,
        "pilot_has_it": lambda f: f.pilot_override and not f.guided,
        "guided": lambda f: f.guided and f.may_engage,
        "not_guided": lambda f: not f.guided,
        "maneuver": lambda f: f.avoiding and f.may_engage and not f.guided,
        "clear": lambda f: not f.avoiding,
        "found_mode": lambda f: f.mode is not None and f.mode == f.found_mode,
        "other_mode": lambda f: not f.guided and f.mode != f.found_mode,
        "timeout": lambda f: f.phase_age_s > f.takeover_timeout_s,
        "armed": lambda f: f.armed,
        "disarmed": lambda f: not f.armed,
    }
)

D, W, R, M, T, C, B, H, P = (
    Phase.DISARMED,
    Phase.WAITING,
    Phase.READY,
    Phase.MONITORING,
    Phase.TAKING_OVER,
    Phase.COMMANDING,
    Phase.BLIND,
    Phase.HANDING_BACK,
    Phase.PILOT,
)

# mission -> phase -> ((event, next phase), ...) in priority order. The whole behaviour, at a glance.
TABLES: Mapping[str, Mapping[Phase, tuple[tuple[str, Phase], ...]]] = MappingProxyType(
    {
        "point_and_go": MappingProxyType(
            {
                D: (("armed", W),),
                W: (("disarmed", D), ("pilot_has_it", P), ("link_up", R)),
                R: (("disarmed", D), ("heartbeat_lost", W), ("telemetry_stale", W), ("pilot_has_it", P), ("guided", C)),
                C: (("disarmed", D), ("heartbeat_lost", W), ("not_guided", P), ("telemetry_stale", B)),
                B: (("disarmed", D), ("heartbeat_lost", W), ("not_guided", P), ("link_up", C)),
                P: (("disarmed", D), ("guided", C)),
            }
        ),
        "autopilot": MappingProxyType(
            {
                D: (("armed", W),),
                W: (("disarmed", D), ("link_up", M)),
                M: (("disarmed", D), ("heartbeat_lost", W), ("telemetry_stale", W), ("maneuver", T)),
                T: (("disarmed", H), ("heartbeat_lost", W), ("guided", C), ("other_mode", P), ("timeout", M)),
                C: (("disarmed", H), ("heartbeat_lost", W), ("not_guided", P), ("telemetry_stale", B), ("clear", H)),
                B: (("disarmed", H), ("heartbeat_lost", W), ("not_guided", P), ("link_up", C)),
                H: (("heartbeat_lost", W), ("found_mode", M), ("other_mode", P), ("timeout", H)),
                P: (("disarmed", D), ("found_mode", M)),
            }
        ),
    }
)


# ``route`` (#11) flies to the target as point_and_go does, on the planner's route: it engages by the same table.
ENGAGES_AS = MappingProxyType({"route": "point_and_go"})


def next_phase(mission: str, phase: Phase, facts: Facts) -> tuple[Phase, str | None]:
    """The phase after this tick and the event that led there (None: no row applied, the phase stays)."""
    for event, target in TABLES[ENGAGES_AS.get(mission, mission)].get(phase, ()):
        if GUARDS[event](facts):
            return target, event
    return phase, None
