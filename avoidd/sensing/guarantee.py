"""The range the supervisor's guarantee needs with a range sensor (docs/range_sensing.md, section 5).

    R >= 2 r_c + eps + U (P + L + T_d + 2 tau) + e + sqrt(2) (c + p)        (R1)

P the longest gap between two scans, L the longest time from a scan being
taken to its arrival (it then waits up to a tick tau for the update), e the
range error, p the placement error, c the knowledge's cell. With the default
cell c = R / k (k = CELLS_PER_RANGE), (R1) reads R (1 - sqrt(2) / k) >= the rest.

>>> from avoidd.vehicle import VehicleLimits
>>> round(required_range_m(VehicleLimits(300.0, 0.3, 0.02, 0.01, 27.0), 0.1, 0.05, 0.05), 1)
2131.1
"""

from __future__ import annotations

import math

from avoidd.errors import InputError
from avoidd.vehicle import VehicleLimits

CELLS_PER_RANGE = 64  # the default cell is R / 64: 39 m at R = 2500 m, 2.3 m at R = 150 m


def default_cell_m(range_m: float) -> float:
    """The knowledge's default cell side for a sensor of range R."""
    return range_m / CELLS_PER_RANGE


def required_range_m(
    limits: VehicleLimits,
    period_s: float,
    latency_s: float,
    range_error_m: float = 0.0,
    position_error_m: float = 0.0,
    cell_m: float | None = None,
) -> float:
    """The least range R that meets (R1); with cell_m None, the cell is R / CELLS_PER_RANGE."""
    for name, v in (
        ("period_s", period_s),
        ("latency_s", latency_s),
        ("range_error_m", range_error_m),
        ("position_error_m", position_error_m),
    ):
        if not (math.isfinite(v) and v >= 0.0):
            raise InputError("sensing", f"{name}: must be a finite number >= 0, got {v!r}")
    lim = limits
    rest = (
        2.0 * lim.turn_radius_m
        + lim.tolerance_m
        + lim.speed_m_s * (period_s + latency_s + lim.delay_s + 2.0 * lim.step_s)
        + range_error_m
        + math.sqrt(2.0) * position_error_m
    )
    if cell_m is not None:
        return rest + math.sqrt(2.0) * cell_m
    return rest / (1.0 - math.sqrt(2.0) / CELLS_PER_RANGE)
