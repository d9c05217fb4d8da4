"""Sans-I/O MAVLink for avoidd (h11's habit): bytes in, events out; commands in, bytes out.

`Connection` owns pymavlink's generated codec (``pymavlink.dialects.v20.ardupilotmega``)
and nothing else: no socket, no clock. The caller feeds it the bytes a
transport received (``datagrams=True`` when each call is one UDP datagram)
and sends the bytes it returns. Frames are converted
here, once, with `avoidd.frames`: what comes out is in the core's frame
(x east, y north, heading counter-clockwise from east, turn rate positive
to the left), what goes in is in the core's frame too.

Only telemetry from the configured autopilot (system id and component id)
becomes an event; everything else is dropped and counted, malformed frames
are counted (never raised), and values that are not finite or out of range
are ignored and counted.

The package, by idea: `autopilot` (which autopilot and vehicle, which mode is guided), `events` (the
values handed out), `decode` (a message made an event; the counters), `encode` (commands made frames)
and `connection` (the state machine over bytes that joins them). Import from the package.

>>> from pymavlink.dialects.v20 import ardupilotmega as mavlink
>>> ap = Connection(autopilot_sysid=1, autopilot_compid=1)
>>> vehicle = mavlink.MAVLink(None, srcSystem=1, srcComponent=1)
>>> frame = vehicle.attitude_encode(0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0).pack(vehicle)   # yaw 0: north
>>> [round(e.heading_rad, 6) for e in ap.receive_data(frame)]                          # CCW from east
[1.570796]
>>> ap.receive_data(b"\\xfe\\x00garbage")
[]
>>> ap.stats.malformed > 0
True
"""

from avoidd.daemon.protocol.autopilot import (
    PX4_MAIN_MODE_OFFBOARD,
    Autopilot,
    VehicleType,
    guided_custom_mode,
    is_guided,
    mode_name,
)
from avoidd.daemon.protocol.connection import (
    MAV_COMP_ID_OBSTACLE_AVOIDANCE,
    Connection,
)
from avoidd.daemon.protocol.decode import (
    MAX_LOCAL_M,
    MAX_SPEED_M_S,
    Stats,
    decode,
)
from avoidd.daemon.protocol.encode import (
    GRAVITY_M_S2,
    TYPE_MASK_ATTITUDE,
    TYPE_MASK_ROLL_ONLY,
    TYPE_MASK_VELOCITY_YAW_RATE,
    Encoder,
)
from avoidd.daemon.protocol.events import (
    Attitude,
    CommandAck,
    CommandRequest,
    Event,
    Heartbeat,
    Home,
    MissionAck,
    MissionCount,
    MissionItem,
    ParamValue,
    Position,
    WindEstimate,
)
from avoidd.daemon.protocol.ranges import BadScan, DistanceSensorGroups, RangeDecoder, ScanReceived

__all__ = [
    "Autopilot",
    "VehicleType",
    "PX4_MAIN_MODE_OFFBOARD",
    "guided_custom_mode",
    "is_guided",
    "mode_name",
    "MAV_COMP_ID_OBSTACLE_AVOIDANCE",
    "Connection",
    "MAX_LOCAL_M",
    "MAX_SPEED_M_S",
    "Stats",
    "decode",
    "GRAVITY_M_S2",
    "TYPE_MASK_ATTITUDE",
    "TYPE_MASK_ROLL_ONLY",
    "TYPE_MASK_VELOCITY_YAW_RATE",
    "Encoder",
    "Attitude",
    "CommandAck",
    "CommandRequest",
    "Event",
    "Heartbeat",
    "Home",
    "MissionAck",
    "MissionCount",
    "MissionItem",
    "ParamValue",
    "Position",
    "WindEstimate",
    "BadScan",
    "DistanceSensorGroups",
    "RangeDecoder",
    "ScanReceived",
]
