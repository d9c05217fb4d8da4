"""Trajectory CSV files: one convention for every trajectory avoidd and sim-bridge write (docs/outputs.md).

The header names each column's quantity, unit and sign, in the core's frame (x east, y north,
headings and turn rates counter-clockwise positive, as the thesis has them):

    t_s, x_east_m, y_north_m, theta_ccw_rad, <mode column>, omega_cmd_ccw_rad_s

* ``trajectory.csv`` (``avoidd simulate``, ``avoidd --sim``): the mode column is ``supervisor_mode``
  (standby, test, fail_left, ...), the command the turn rate the supervisor issued at t_s;
* sim-bridge's ``--trajectory-out``: the mode column is ``autopilot_mode`` (the autopilot's own name,
  GUIDED, OFFBOARD, ...), the command the last turn rate it received (empty before the first).

The two files differ only in whose mode the fifth column holds, and say so in its name.

>>> import io
>>> f = io.StringIO()
>>> write_trajectory_csv(f, SUPERVISOR_MODE, [(0.0, 1.0, 2.0, 0.5, "standby", 0.3)])
>>> for line in f.getvalue().splitlines():
...     print(line)
t_s,x_east_m,y_north_m,theta_ccw_rad,supervisor_mode,omega_cmd_ccw_rad_s
0.000000,1.000000,2.000000,0.500000000,standby,0.300000000
"""

from __future__ import annotations

import csv
import math
from collections.abc import Iterable
from dataclasses import dataclass
from typing import TextIO

from avoidd.errors import InputError

POSE_COLUMNS = ("t_s", "x_east_m", "y_north_m", "theta_ccw_rad")
COMMAND_COLUMN = "omega_cmd_ccw_rad_s"
# In wind, trajectory.csv adds: the course over the ground, the air mass's velocity over the ground (east,
# north), and the largest |heading rate| the ground track needed over the step before t.
WIND_COLUMNS = ("course_ccw_rad", "wind_east_m_s", "wind_north_m_s", "heading_rate_abs_rad_s")
SUPERVISOR_MODE = "supervisor_mode"  # trajectory.csv
AUTOPILOT_MODE = "autopilot_mode"  # sim-bridge --trajectory-out


def trajectory_header(mode_column: str) -> tuple[str, ...]:
    """The header of a trajectory CSV whose fifth column is `mode_column`."""
    return (*POSE_COLUMNS, mode_column, COMMAND_COLUMN)


@dataclass(frozen=True, slots=True)
class TrajectoryCsvRow:
    """One row: the pose at t_s (core frame), a mode's name, a turn-rate command (nan: none yet)."""

    t_s: float
    x_m: float
    y_m: float
    theta_rad: float
    mode: str
    omega_cmd_rad_s: float
    extra: tuple[float, ...] = ()  # in wind, WIND_COLUMNS' values (course, wind east and north, heading rate)


def write_trajectory_csv(
    f: TextIO,
    mode_column: str,
    rows: Iterable[tuple[float, float, float, float, str, float]],
    extra_columns: tuple[str, ...] = (),
    extra_rows: Iterable[tuple[float, ...]] = (),
) -> None:
    """The header, then (t, x, y, theta, mode, omega_cmd) rows: microsecond times and positions,
    nanoradian angles and rates, an empty command where it is nan; `extra_columns` (WIND_COLUMNS) after them,
    one `extra_rows` tuple per row, written with nine decimals."""
    w = csv.writer(f)
    w.writerow(trajectory_header(mode_column) + extra_columns)
    extras = iter(extra_rows) if extra_columns else None
    for t, x, y, th, mode, cmd in rows:
        row = (f"{t:.6f}", f"{x:.6f}", f"{y:.6f}", f"{th:.9f}", mode, f"{cmd:.9f}" if math.isfinite(cmd) else "")
        w.writerow(row if extras is None else row + tuple(f"{v:.9f}" for v in next(extras)))


def read_trajectory_csv(f: TextIO, mode_column: str, source: str) -> list[TrajectoryCsvRow]:
    """The rows of a trajectory CSV with this mode column, and WIND_COLUMNS after it or not; InputError (naming the
    file) for any other header."""
    r = csv.reader(f)
    header = tuple(next(r, ()))
    base = trajectory_header(mode_column)
    if header not in (base, base + WIND_COLUMNS):
        raise InputError(source, f"header {','.join(header)!r} is not {','.join(base)!r} (+ the wind columns)")
    n = len(header)
    out = []
    for line, row in enumerate(r, start=2):
        try:
            if len(row) != n:
                raise ValueError
            t, x, y, th, mode, cmd = row[:6]
            extra = tuple(float(v) for v in row[6:])
            out.append(
                TrajectoryCsvRow(float(t), float(x), float(y), float(th), mode, float(cmd) if cmd else math.nan, extra)
            )
        except ValueError:
            raise InputError(f"{source}: line {line}", f"is not {n} values: {row!r}") from None
    return out
