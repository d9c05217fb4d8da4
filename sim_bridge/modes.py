"""Flight modes as the autopilots number them: one table from (autopilot, vehicle type) to custom_mode.

The emulator thinks in a handful of generic modes (`Mode`); the wire carries
each autopilot's own ``custom_mode``:

* PX4 packs a main mode into bits 16-23 and a sub mode into bits 24-31
  (``px4_custom_mode.h``): OFFBOARD is 6 << 16, AUTO.LOITER ("Hold")
  4 << 16 | 3 << 24, AUTO.MISSION 4 << 16 | 4 << 24, AUTO.RTL 4 << 16 | 5 << 24.
* ArduPilot numbers its modes per vehicle: ArduCopter GUIDED 4, LOITER 5,
  AUTO 3, RTL 6; ArduPlane GUIDED 15, LOITER 12, AUTO 10, RTL 11;
  Rover GUIDED 15, HOLD 4, LOITER 5, AUTO 10, RTL 11.

`Mode.GUIDED` is ArduPilot's GUIDED and PX4's OFFBOARD: the one mode in
which the emulator takes setpoints.

>>> f = Flavour(Autopilot.PX4, VehicleType.COPTER)
>>> custom_mode(f, Mode.GUIDED) == 6 << 16, mode_name(f, Mode.GUIDED)
(True, 'OFFBOARD')
>>> mode_from_custom(Flavour(Autopilot.ARDUPILOT, VehicleType.PLANE), 15)
<Mode.GUIDED: 'guided'>
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

from avoidd.errors import InputError


class Autopilot(Enum):
    PX4 = "px4"
    ARDUPILOT = "ardupilot"


class VehicleType(Enum):
    COPTER = "copter"
    PLANE = "plane"
    ROVER = "rover"


class Mode(Enum):
    """Generic modes; what the vehicle does in each is `autopilot.demand`'s business."""

    MANUAL = "manual"  # the pilot holds the course: straight at the set speed
    GUIDED = "guided"  # ArduPilot GUIDED, PX4 OFFBOARD: setpoints fly the vehicle
    HOLD = "hold"  # stop (copter, rover) or circle (plane) where it is
    LOITER = "loiter"  # as HOLD
    AUTO = "auto"  # the autopilot's own mission: fly to the scenario's target
    RTL = "rtl"  # fly back to the start (home)


@dataclass(frozen=True, slots=True)
class Flavour:
    """Which autopilot, on which airframe."""

    autopilot: Autopilot
    vehicle_type: VehicleType

    @property
    def is_px4(self) -> bool:
        return self.autopilot is Autopilot.PX4

    @property
    def is_plane(self) -> bool:
        return self.vehicle_type is VehicleType.PLANE


def _px4(main: int, sub: int = 0) -> int:
    return (main << 16) | (sub << 24)


_PX4_MODES: dict[Mode, tuple[int, str]] = {
    Mode.MANUAL: (_px4(1), "MANUAL"),
    Mode.GUIDED: (_px4(6), "OFFBOARD"),
    Mode.HOLD: (_px4(4, 3), "AUTO.LOITER"),
    Mode.AUTO: (_px4(4, 4), "AUTO.MISSION"),
    Mode.RTL: (_px4(4, 5), "AUTO.RTL"),
}

# (autopilot, vehicle type) -> mode -> (custom_mode, the autopilot's own name): the one table.
CUSTOM_MODES: dict[tuple[Autopilot, VehicleType], dict[Mode, tuple[int, str]]] = {
    (Autopilot.PX4, VehicleType.COPTER): _PX4_MODES,
    (Autopilot.PX4, VehicleType.PLANE): _PX4_MODES,
    (Autopilot.PX4, VehicleType.ROVER): _PX4_MODES,
    (Autopilot.ARDUPILOT, VehicleType.COPTER): {
        Mode.MANUAL: (0, "STABILIZE"),
        Mode.AUTO: (3, "AUTO"),
        Mode.GUIDED: (4, "GUIDED"),
        Mode.LOITER: (5, "LOITER"),
        Mode.RTL: (6, "RTL"),
        Mode.HOLD: (17, "BRAKE"),
    },
    (Autopilot.ARDUPILOT, VehicleType.PLANE): {
        Mode.MANUAL: (0, "MANUAL"),
        Mode.AUTO: (10, "AUTO"),
        Mode.RTL: (11, "RTL"),
        Mode.LOITER: (12, "LOITER"),
        Mode.GUIDED: (15, "GUIDED"),
    },
    (Autopilot.ARDUPILOT, VehicleType.ROVER): {
        Mode.MANUAL: (0, "MANUAL"),
        Mode.HOLD: (4, "HOLD"),
        Mode.LOITER: (5, "LOITER"),
        Mode.AUTO: (10, "AUTO"),
        Mode.RTL: (11, "RTL"),
        Mode.GUIDED: (15, "GUIDED"),
    },
}

# Where a setpoint timeout leaves the vehicle (PX4's COM_OBL_ACT: Hold; ArduPilot stays in GUIDED and stops).
FAILSAFE_MODE: dict[Autopilot, Mode] = {Autopilot.PX4: Mode.HOLD, Autopilot.ARDUPILOT: Mode.GUIDED}


def modes_of(flavour: Flavour) -> dict[Mode, tuple[int, str]]:
    return CUSTOM_MODES[(flavour.autopilot, flavour.vehicle_type)]


def custom_mode(flavour: Flavour, mode: Mode) -> int:
    """The HEARTBEAT custom_mode of `mode`; KeyError if this flavour has no such mode."""
    return modes_of(flavour)[mode][0]


def mode_name(flavour: Flavour, mode: Mode) -> str:
    return modes_of(flavour)[mode][1]


def mode_from_custom(flavour: Flavour, value: int) -> Mode | None:
    """The generic mode of a custom_mode, None if this flavour has none such."""
    for mode, (number, _) in modes_of(flavour).items():
        if number == value:
            return mode
    return None


def parse_mode(flavour: Flavour, text: str, where: str = "--mode") -> Mode:
    """A mode from its generic name or the autopilot's own (``offboard``, ``AUTO.LOITER``, ``brake``)."""
    key = text.strip().lower()
    table = modes_of(flavour)
    for mode, (_, name) in table.items():
        if key in (mode.value, name.lower()):
            return mode
    names = sorted({m.value for m in table} | {n.lower() for _, n in table.values()})
    raise InputError(
        where,
        f"{text!r} is not a mode of {flavour.autopilot.value} {flavour.vehicle_type.value}; one of: {', '.join(names)}",
    )
