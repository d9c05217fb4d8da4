"""Range sensors as values (docs/range_sensing.md): scans, what each source's readings assert, where a scan was taken.

`scan` (RangeScan: per-sector distances, directions and widths in the core's
frame, min and max range, the sensor's time; rejected with a ScanError when
it could assert something false), `source` (SourceModel: the per-source
semantics, Beam.SECTOR / RAY / POINTS, with the safe default RAY, error
bounds and mounting), `pose` (PoseHistory and its arc interpolation,
ClockMap from the sensor's clock to the telemetry clock), `claims`
(ScanClaims: the free radius and shadow start of a placed scan, F and S),
`guarantee` (the range the supervisor's guarantee needs, (R1)) and `lidar`
(a simulated lidar over the real obstacles). The knowledge the scans build
is in `avoidd.mapping` (range_observation, range_update, known_cells,
range_mapping). Every name is re-exported here.
"""

from avoidd.sensing.claims import ScanClaims, ScanOutline, claims_of, sensor_pose
from avoidd.sensing.guarantee import CELLS_PER_RANGE, default_cell_m, required_range_m
from avoidd.sensing.lidar import LidarModel, sector_minima, simulated_scan
from avoidd.sensing.pose import CLOCK_WINDOW, ClockMap, Pose, PoseHistory, interpolate
from avoidd.sensing.scan import MAVLINK_MAX_RANGE_M, MAX_SECTORS, RangeScan, ScanError, ScanFrame, uniform_scan
from avoidd.sensing.source import DENSE_LIDAR, Beam, SourceModel

__all__ = [
    "CELLS_PER_RANGE",
    "CLOCK_WINDOW",
    "DENSE_LIDAR",
    "MAVLINK_MAX_RANGE_M",
    "MAX_SECTORS",
    "Beam",
    "ClockMap",
    "LidarModel",
    "Pose",
    "PoseHistory",
    "RangeScan",
    "ScanClaims",
    "ScanError",
    "ScanFrame",
    "ScanOutline",
    "SourceModel",
    "claims_of",
    "default_cell_m",
    "interpolate",
    "required_range_m",
    "sector_minima",
    "sensor_pose",
    "simulated_scan",
    "uniform_scan",
]
