"""`avoidd --sim`'s outcome: the emulator's own trajectory file read back, with the daemon's modes, as a result.

The trajectory is sim-bridge's ``--trajectory-out`` (avoidd.files.trajectory_csv), one row per
scenario step on the emulator's clock; the mode at each row is the one the daemon last reported.
In wind the file holds the ground track and the wind's columns (course, the wind, the heading rate
flown), and the result carries them into trajectory.csv and summary.json as `avoidd simulate` does.
Clearance and collision are measured here against the scenario's real obstacles.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from avoidd.files.scenario import Scenario
from avoidd.files.trajectory_csv import AUTOPILOT_MODE, read_trajectory_csv
from avoidd.offline.simulate import SimulationResult, Trajectory
from avoidd.supervisor import Mode


@dataclass(frozen=True, slots=True)
class Row:
    """One row of the emulator's trajectory file (core frame, its own clock); `wind` its WIND_COLUMNS, if any."""

    time_s: float
    x_m: float
    y_m: float
    heading_rad: float
    command_rad_s: float
    wind: tuple[float, ...] = ()  # course, wind east, wind north, |heading rate| (in wind)


def read_emulator_trajectory(path: Path) -> list[Row]:
    """sim-bridge's ``--trajectory-out`` CSV (avoidd.files.trajectory_csv; the command nan before the first)."""
    with path.open(newline="", encoding="utf-8") as f:
        rows = read_trajectory_csv(f, AUTOPILOT_MODE, str(path))
    return [Row(r.t_s, r.x_m, r.y_m, r.theta_rad, r.omega_cmd_rad_s, r.extra) for r in rows]


def sim_result(sc: Scenario, rows: Sequence[Row], modes: list[tuple[float, Mode]], wall_s: float) -> SimulationResult:
    """The flight as `avoidd simulate` reports one: to the first row within the arrival radius, t = 0 at the first."""
    world = sc.world()
    tx, ty = sc.target
    ts: list[float] = []
    xs: list[float] = []
    ys: list[float] = []
    ths: list[float] = []
    ms: list[Mode] = []
    cmds: list[float] = []
    extra: tuple[list[float], ...] = ([], [], [], [])  # course, wind_x, wind_y, heading_rate (in wind)
    mode_time = {m.value: 0.0 for m in Mode}
    i, mode = 0, Mode.STANDBY
    reached, min_clear, transitions = False, math.inf, 0
    rc = sc.track_limits.turn_radius_m
    t_first = rows[0].time_s if rows else 0.0  # the emulator's clock when the flight began: t = 0 here
    for row in rows:
        while i < len(modes) and modes[i][0] <= row.time_s + 1e-9:
            if modes[i][1] is not mode:
                transitions += 1
            mode = modes[i][1]
            i += 1
        hood = world.near(row.x_m, row.y_m, 4.0 * rc)
        d = min((world.obstacles[k].distance(row.x_m, row.y_m) for k in hood), default=math.inf)
        min_clear = min(min_clear, d)
        t = row.time_s - t_first
        if ts:
            mode_time[ms[-1].value] += t - ts[-1]
        ts.append(t)
        xs.append(row.x_m)
        ys.append(row.y_m)
        ths.append(row.heading_rad)
        ms.append(mode)
        cmds.append(row.command_rad_s if math.isfinite(row.command_rad_s) else 0.0)
        if sc.wind is not None and len(row.wind) == len(extra):
            for col, v in zip(extra, row.wind, strict=True):
                col.append(v)
        if math.hypot(tx - row.x_m, ty - row.y_m) <= sc.arrival_radius_m:
            reached = True
            break
    if extra[0] and math.isnan(extra[0][0]):  # at rest at the first row (a copter waiting): the heading
        extra[0][0] = ths[0]
    traj = Trajectory(tuple(ts), tuple(xs), tuple(ys), tuple(ths), tuple(ms), tuple(cmds), *map(tuple, extra))
    return SimulationResult(
        sc, traj, reached, min_clear <= 0.0, min_clear, ts[-1] if ts else 0.0, mode_time, transitions, 0, wall_s
    )
