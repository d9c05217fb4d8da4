"""What the guarantee needs of its inputs, checked in one place for every way in.

The scenario loader, the daemon's configuration and the replay (and through
them every world file and command-line limit) call these functions, so a
world, a vehicle or a target the supervisor cannot guarantee is refused the
same way whichever door it came through. Each check raises `InputError(field,
message)`, the field as the input names it (``target``, ``sensing.range_m``,
``obstacles[3]``); the caller puts its file in front.

What is checked, and why:

* theorem 1 needs both avoidance maneuvers viable at the start and the target
  outside every obstacle (a target inside one is never reached, and the
  mission then flies at it until the supervisor holds it off for ever);
* theorem 3 needs the obstacles at least 2 (r_c + eps) apart (`avoidd.world`),
  found through the spatial index (an STRtree), not pair by pair;
* section 6.4 needs a sensing range R >= 2 r_c in a partially known world;
* the arithmetic needs finite, plausible magnitudes. The bounds below are far
  beyond any vehicle avoidd flies and well inside what floats carry exactly
  enough: past them squares overflow (a start at 1e300 m), GEOS loses the
  geometry (an inclusion circle of 1e300 m), or the shadow-area mapping does
  (a range of 1e15 m: shadows extruded that far have a resolution of 0.25 m, the
  free region swallows the obstacle and its approximation is carved away,
  which ended in a collision), or a simulation never ends (tau = 1e-7 s).

The bounds (SI units; stated in the README):

==============================  ==========================================
coordinates, radii, ranges      at most 1e7 m (10,000 km) in magnitude
speed U                         at most 1e4 m/s
turn rate omega_max             at most 100 rad/s
turn radius r_c = U / omega     at most 1e7 m
delay T_d                       at most 60 s
step tau                        from 1e-4 s to 60 s
tolerance eps                   at most 1e6 m
time                            at most 1e7 s, and at most 2,000,000 steps
==============================  ==========================================

>>> plain_number(3), plain_number(True), plain_number(float("nan")), plain_number(10**400)
(3.0, None, None, None)
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from avoidd.errors import InputError, short_repr
from avoidd.geometry.measurement import FloatArray
from avoidd.geometry.obstacles import Obstacle
from avoidd.supervisor.guards import left_center, right_center
from avoidd.vehicle import MAX_POSITION_M, VehicleLimits, VehicleState, arc, check_measured
from avoidd.world import KnownWorld, bounds_array, min_separation_m, separation_violation

MAX_COORDINATE_M = MAX_POSITION_M
MAX_SPEED_M_S = 1.0e4
MAX_TURN_RATE_RAD_S = 100.0
MAX_TURN_RADIUS_M = 1.0e7
MAX_DELAY_S = 60.0
MIN_STEP_S, MAX_STEP_S = 1.0e-4, 60.0
MAX_TOLERANCE_M = 1.0e6
MAX_TIME_S = 1.0e7
MAX_STEPS = 2_000_000  # a simulation's rows: about 0.5 GB of trajectory at the most

Namer = Callable[[int], str]


def _index_name(i: int) -> str:
    return f"obstacles[{i}]"


def plain_number(v: Any) -> float | None:
    """`v` as a float when it is a finite int or float (not a bool, not an int past a float's range), else None."""
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        return None
    try:
        f = float(v)
    except OverflowError:
        return None
    return f if math.isfinite(f) else None


def bounded(v: Any, field: str, hi: float, *, lo: float = -math.inf, unit: str = "", positive: bool = False) -> float:
    """`v` as a float in [lo, hi] (and > 0 when `positive`), else InputError naming `field` and the bound."""
    f = plain_number(v)
    if f is None:
        raise InputError(field, f"must be a finite number, got {_short(v)}")
    if positive and f <= 0.0:
        raise InputError(field, f"must be positive, got {f:g}")
    if not lo <= f <= hi:
        lo_text = f"{lo:g}{unit}" if math.isfinite(lo) else ""
        raise InputError(field, f"{f:g}{unit} is out of the plausible range {lo_text}..{hi:g}{unit}")
    return f


def coordinate(v: Any, field: str) -> float:
    """A position coordinate: finite and at most MAX_COORDINATE_M in magnitude."""
    return bounded(v, field, MAX_COORDINATE_M, lo=-MAX_COORDINATE_M, unit=" m")


def _short(v: Any) -> str:
    return short_repr(v)


def check_limits(lim: VehicleLimits, where: str = "vehicle") -> None:
    """U, omega_max, r_c, T_d, tau and eps within their bounds (VehicleLimits itself checks they are positive)."""
    bounded(lim.speed_m_s, f"{where}.speed_m_s", MAX_SPEED_M_S, unit=" m/s")
    bounded(lim.max_turn_rate_rad_s, f"{where}.max_turn_rate_rad_s", MAX_TURN_RATE_RAD_S, unit=" rad/s")
    bounded(lim.delay_s, f"{where}.delay_s", MAX_DELAY_S, unit=" s")
    bounded(lim.step_s, f"{where}.step_s", MAX_STEP_S, lo=MIN_STEP_S, unit=" s")
    bounded(lim.tolerance_m, f"{where}.tolerance_m", MAX_TOLERANCE_M, unit=" m")
    if lim.turn_radius_m > MAX_TURN_RADIUS_M:
        raise InputError(
            f"{where}.max_turn_rate_rad_s",
            f"gives r_c = U / omega_max = {lim.turn_radius_m:g} m, beyond the plausible {MAX_TURN_RADIUS_M:g} m",
        )


def check_duration(max_time_s: float, step_s: float, field: str = "max_time_s") -> None:
    """A simulation of at most MAX_TIME_S and MAX_STEPS steps of tau (its rows are kept in memory)."""
    bounded(max_time_s, field, MAX_TIME_S, unit=" s", positive=True)
    steps = max_time_s / step_s
    if steps > MAX_STEPS:
        raise InputError(
            field,
            f"{max_time_s:g} s at step_s {step_s:g} s is {steps:.3g} steps, more than the {MAX_STEPS:,} a "
            "simulation keeps (raise step_s or lower max_time_s)",
        )


def check_extent(obstacles: Sequence[Obstacle], name: Namer = _index_name, boxes: FloatArray | None = None) -> None:
    """Every bounded obstacle lies within MAX_COORDINATE_M of the origin (walls are checked by their points).

    `boxes`: the obstacles' `bounds_array`, when the caller has it.
    """
    if not obstacles:
        return
    b = bounds_array(obstacles) if boxes is None else boxes
    finite = np.isfinite(b).all(axis=1)
    with np.errstate(invalid="ignore"):
        beyond = np.asarray(finite & (np.abs(b) > MAX_COORDINATE_M).any(axis=1))
    for i in np.flatnonzero(~finite).tolist():  # walls: their two points
        o = obstacles[i]
        pts = (getattr(o, "v0", (0.0, 0.0)), getattr(o, "v1", (0.0, 0.0)))
        if any(abs(c) > MAX_COORDINATE_M for p in pts for c in p):
            beyond[i] = True
    if beyond.any():
        i = int(np.flatnonzero(beyond)[0])
        raise InputError(name(i), f"reaches beyond {MAX_COORDINATE_M:g} m from the origin (the plausible bound)")


def sensing_shortfall(range_m: float, lim: VehicleLimits) -> str | None:
    """Section 6.4 needs R >= 2 r_c: the reason, when R is short, else None."""
    need = 2.0 * lim.turn_radius_m
    if range_m >= need:
        return None
    return (
        f"is {range_m:g} m, less than 2 r_c = {need:.1f} m; section 6.4's guarantee needs "
        "range_m >= 2 r_c (set allow_short_range: true to fly anyway)"
    )


def check_sensing(range_m: Any, lim: VehicleLimits, field: str = "sensing.range_m", allow_short: bool = False) -> str:
    """A sensing range in bounds and long enough; returns the warning when `allow_short` lets a short one through."""
    bounded(range_m, field, MAX_COORDINATE_M, unit=" m", positive=True)
    short = sensing_shortfall(float(range_m), lim)
    if short is not None and not allow_short:
        raise InputError(field, short)
    return "" if short is None else f"{field} {short.split(';')[0]}: no safety guarantee"


Margin = tuple[float, str]  # in wind (docs/wind.md): the largest margin M_max, and the wind described ("" in calm air)


def check_separation(
    obstacles: Sequence[Obstacle],
    lim: VehicleLimits,
    name: Namer = _index_name,
    margin: Margin = (0.0, ""),
    boxes: FloatArray | None = None,
) -> None:
    """Theorem 3: no two obstacles closer than 2 (r_c + eps + M) (candidates from the STRtree of `avoidd.world`).

    M is 0 in calm air; in wind the largest per-tick margin M_max, and r_c the wind's R_w (docs/wind.md).
    `boxes`: the obstacles' `bounds_array`, when the caller has it.
    """
    extra, wind = margin
    required = min_separation_m(lim.turn_radius_m, lim.tolerance_m + extra)
    bad = separation_violation(obstacles, required, boxes)
    if bad is not None:
        i, j, d = bad
        if not wind:
            need = f"theorem 3 needs at least 2 (r_c + eps) = {required:.1f} m"
            terms = f"r_c = {lim.turn_radius_m:.1f} m, eps = {lim.tolerance_m:.1f} m"
        else:
            need = f"theorem 3 in this wind needs at least 2 (R_w + eps + M_max) = {required:.1f} m"
            terms = f"R_w = {lim.turn_radius_m:.1f} m, eps = {lim.tolerance_m:.1f} m, M_max = {extra:.2f} m in {wind}"
        raise InputError(name(i), f"is {d:.1f} m from {name(j)}; {need} between obstacles ({terms})")


def inside(world: KnownWorld, x: float, y: float) -> int | None:
    """The first obstacle (by index) that holds P, through the grid, or None."""
    for i in world.near(x, y, 0.0):
        if world.obstacles[i].distance(x, y) <= 0.0:
            return i
    return None


def check_free(world: KnownWorld, point: Sequence[float], field: str, name: Namer = _index_name) -> None:
    """The point (a start, a target) lies outside every obstacle."""
    i = inside(world, float(point[0]), float(point[1]))
    if i is not None:
        raise InputError(field, f"lies inside {name(i)}")


def check_start(
    world: KnownWorld, lim: VehicleLimits, start: VehicleState, name: Namer = _index_name, margin: Margin = (0.0, "")
) -> None:
    """Theorem 1's assumption: both maneuvers viable from the start, and from where the first command acts (T_d on).

    In wind the maneuvers are the ground circles of radius R_w from the start's course, and the clearance adds
    the largest margin M_max (`margin`).
    """
    extra, wind = margin
    radius = lim.turn_radius_m + lim.tolerance_m + extra
    need = f"R_w + eps + M_max in {wind}" if wind else "r_c + eps"
    eff = arc(start, 0.0, lim.delay_s, lim.speed_m_s)
    for where, st in (("start", start), ("start (after the delay T_d)", eff)):
        for side, c in (("left", left_center(st, lim.turn_radius_m)), ("right", right_center(st, lim.turn_radius_m))):
            for i in world.near(c[0], c[1], radius):
                d = world.obstacles[i].distance(*c)
                if d <= radius:
                    raise InputError(
                        "start",
                        f"the {side} avoidance maneuver from the {where} is not viable: its centre is "
                        f"{d:.1f} m from {name(i)}, it must be more than {need} = {radius:.1f} m",
                    )


def check_world(
    obstacles: Sequence[Obstacle],
    lim: VehicleLimits,
    *,
    start: VehicleState | None = None,
    target: Sequence[float] | None = None,
    name: Namer = _index_name,
    world: KnownWorld | None = None,
    margin: Margin = (0.0, ""),
) -> KnownWorld:
    """Everything above that a world, a vehicle, a start and a target allow; the indexed world it checked on.

    `world`: the same obstacles already indexed (else they are indexed here).
    """
    check_limits(lim)
    boxes = world.boxes if world is not None and world.obstacles is obstacles else bounds_array(obstacles)
    check_extent(obstacles, name, boxes)
    check_separation(obstacles, lim, name, margin, boxes)
    if world is None:
        world = KnownWorld(tuple(obstacles), cell_m=max(2.0 * lim.turn_radius_m, 1.0))
    if start is not None:
        check_free(world, (start.x_m, start.y_m), "start", name)
    if target is not None:
        check_free(world, target, "target", name)
    if start is not None:
        check_start(world, lim, start, name, margin)
    return world


check_state = check_measured  # a measured state the supervisor can use (it calls this every tick)
