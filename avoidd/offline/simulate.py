"""Headless closed loop: the unicycle plant, the supervisor, one row per step tau.

The plant integrates eq. 3.22 exactly with its own delay line; the
supervisor sees the plant's state at each tick and its command reaches the
plant T_d later. Collision and clearance are measured against the real
obstacles here, independently of the supervisor's decisions.

In wind (the scenario's ``wind:`` block, docs/wind.md) the plant is
avoidd.offline.wind_plant's airframe in a moving air mass, the supervisor is
given the ground track (x, y, course) and the wind's limits and margins, and
the trajectory gains the course, the wind and the heading rate the track needed.
"""

from __future__ import annotations

import math
import time
from collections import Counter, deque
from collections.abc import Iterator
from dataclasses import dataclass
from itertools import pairwise
from typing import Protocol

import numpy as np
import shapely
from shapely.strtree import STRtree

from avoidd.files.scenario import Scenario
from avoidd.files.trajectory_csv import SUPERVISOR_MODE, WIND_COLUMNS, trajectory_header
from avoidd.offline.route_pilot import scenario_pilot
from avoidd.offline.wind_plant import WindPlant
from avoidd.planner.replan import PlanEvent
from avoidd.planner.route import Route
from avoidd.supervisor.modes import Mode
from avoidd.supervisor.supervisor import Supervisor
from avoidd.vehicle import DelayLine, VehicleState, arc, wrap_angle
from avoidd.world import KnownWorld

TRAJECTORY_HEADER = trajectory_header(SUPERVISOR_MODE)  # trajectory.csv's columns, in Trajectory's order
# In wind, after those: the course over the ground, the wind (east, north), the heading rate the track needed.
WIND_HEADER = WIND_COLUMNS
PATH_COARSE = 8  # path_clearance_m measures every this-many-th sample first


@dataclass(frozen=True)
class Trajectory:
    """One row per step: t (s), x east and y north (m, on the ground), theta (rad, CCW from east: the heading),
    the supervisor's mode, and omega_cmd (rad/s, CCW positive), the command issued at t; trajectory.csv holds them
    as TRAJECTORY_HEADER. In wind also course (rad, CCW from east, over the ground), wind_x, wind_y (m/s, the air
    mass over the ground) and heading_rate (the largest |heading rate| the track needed over the step before t,
    rad/s), as WIND_HEADER."""

    t: tuple[float, ...]
    x: tuple[float, ...]
    y: tuple[float, ...]
    theta: tuple[float, ...]
    mode: tuple[Mode, ...]
    omega_cmd: tuple[float, ...]
    course: tuple[float, ...] = ()
    wind_x: tuple[float, ...] = ()
    wind_y: tuple[float, ...] = ()
    heading_rate: tuple[float, ...] = ()

    def __len__(self) -> int:
        return len(self.t)


@dataclass(frozen=True)
class SimulationResult:
    scenario: Scenario
    trajectory: Trajectory
    reached: bool
    collided: bool
    min_clearance_m: float
    time_s: float
    mode_time_s: dict[str, float]
    transitions: int
    degraded_ticks: int
    wall_time_s: float
    knowledge: Knowledge | None = None  # the world model flown through, when it was not the known world
    mission: str = "point_and_go"  # the mission controller flown (scenario.mission unless a supervisor was given)
    plans: tuple[PlanEvent, ...] = ()  # route missions: every plan, why, and what came of it
    routes: tuple[Route, ...] = ()  # route missions: every route planned, in order

    @property
    def ok(self) -> bool:
        return self.reached and not self.collided

    @property
    def status(self) -> str:
        """The outcome as the command line prints it: reached or NOT reached, and COLLISION if there was one."""
        return ("reached" if self.reached else "NOT reached") + (", COLLISION" if self.collided else "")

    def max_maneuver_turn_rad(self) -> float:
        """The most the heading turned within one avoidance maneuver: past 2 pi it loitered on a circle."""
        tr = self.trajectory
        best = total = 0.0
        for i in range(1, len(tr)):
            if tr.mode[i].avoiding and tr.mode[i] is tr.mode[i - 1]:
                total += abs(wrap_angle(tr.theta[i] - tr.theta[i - 1]))
                best = max(best, total)
            else:
                total = 0.0
        return best

    def summary(self) -> dict[str, object]:
        sc = self.scenario
        straight = math.hypot(sc.target[0] - sc.start.x_m, sc.target[1] - sc.start.y_m)
        straight_s = max(straight - sc.arrival_radius_m, 0.0) / _straight_speed_m_s(sc)
        out: dict[str, object] = {
            "scenario": sc.name,
            "reached": self.reached,
            "collided": self.collided,
            "min_clearance_m": round(self.min_clearance_m, 3),
            "time_s": round(self.time_s, 6),
            "straight_line_time_s": round(straight_s, 6),
            "detour_ratio": round(self.time_s / straight_s, 6) if straight_s > 0 else None,
            "mode_time_s": {k: round(v, 6) for k, v in self.mode_time_s.items()},
            "mode_transitions": self.transitions,
            "max_turn_in_one_maneuver_rad": round(self.max_maneuver_turn_rad(), 3),
            "degraded_ticks": self.degraded_ticks,
            "steps": len(self.trajectory),
            "speedup_x_real_time": round(self.time_s / self.wall_time_s, 1) if self.wall_time_s > 0 else None,
            "mission": self.mission,
            **self.route_summary(straight),
        }
        wl = sc.wind_limits
        if wl is not None:
            tr = self.trajectory
            seen = max((math.hypot(a, b) for a, b in zip(tr.wind_x, tr.wind_y, strict=True)), default=0.0)
            out["wind"] = {
                "wind": wl.wind.describe(),
                "max_wind_m_s": round(wl.wind.max_speed_m_s, 3),
                "turn_radius_m": round(wl.turn_radius_m, 3),
                "tolerance_m": round(wl.tolerance_m, 3),
                "margin_max_m": round(wl.margins.margin_max_m, 3),
                "max_heading_rate_needed_rad_s": round(max(tr.heading_rate, default=0.0), 6),
                "max_turn_rate_rad_s": wl.airframe.max_turn_rate_rad_s,
                "max_wind_seen_m_s": round(seen, 3),
            }
        return out

    def flown_m(self) -> float:
        """The length of the flown path (the trajectory's chords)."""
        tr = self.trajectory
        return float(np.sum(np.hypot(np.diff(tr.x), np.diff(tr.y)))) if len(tr) > 1 else 0.0

    def route_summary(self, straight_m: float) -> dict[str, object]:
        """Route missions: the first route's length, the detour against it and the straight line, the plans."""
        if self.mission != "route":
            return {}
        flown = self.flown_m()
        first = self.routes[0].length_m if self.routes else None
        reasons = Counter(p.reason.value for p in self.plans[1:])
        outcome = self.plans[-1].outcome.value if self.plans else None
        # plans that found no route: point-and-go flew until the next (the supervisor keeping it safe)
        fallbacks = sum(p.outcome.value == "no_route" for p in self.plans)
        return {
            "route_length_m": round(first, 3) if first is not None else None,
            "route_margin_m": round(self.routes[0].margin_m, 3) if self.routes else None,  # m, or what the goal allowed
            "flown_m": round(flown, 3),
            "detour_vs_route": round(flown / first, 6) if first else None,
            "detour_vs_straight": round(flown / straight_m, 6) if straight_m > 0 else None,
            "replans": sum(reasons.values()),
            "replans_by_reason": dict(sorted(reasons.items())),
            "point_and_go_fallbacks": fallbacks,
            "last_plan": {"outcome": outcome, "message": self.plans[-1].message} if self.plans else None,
        }


def _straight_speed_m_s(sc: Scenario) -> float:
    """The ground speed along the straight line to the target: U in calm air, U +/- the steady wind's share in wind."""
    if sc.wind is None:
        return sc.limits.speed_m_s
    from avoidd.wind.triangle import ground_speed_on_course

    bearing = math.atan2(sc.target[1] - sc.start.y_m, sc.target[0] - sc.start.x_m)
    return ground_speed_on_course(bearing, sc.limits.speed_m_s, *sc.wind.steady_m_s)


def path_clearance_m(world: KnownWorld, xs: np.ndarray, ys: np.ndarray) -> float:
    """min over samples and obstacles of d_Q(sample), vectorised per obstacle over the samples near it.

    Exact, with less work: d_Q is 1-Lipschitz, so a sample is at least d_Q(S) - |P - S| from the
    obstacle for any measured sample S; every PATH_COARSE-th sample is measured first, and only
    the samples whose bound from the nearest of those could beat the minimum are measured too.
    """
    best = math.inf
    if len(xs) == 0:
        return best
    for i, lower in _nearest_first(world, xs, ys):
        if lower >= best:
            break  # every obstacle left is at least `best` from every sample
        o = world.obstacles[i]
        b = o.bounds
        if all(math.isfinite(v) for v in b):
            # Only samples within `best` of the box can come nearer than the best so far.
            near = (xs >= b[0] - best) & (xs <= b[2] + best) & (ys >= b[1] - best) & (ys <= b[3] + best)
            if not near.any():
                continue
            px, py = xs[near], ys[near]
        else:
            px, py = xs, ys
        n = len(px)
        if n <= 4 * PATH_COARSE:
            best = min(best, float(np.min(o.distances(px, py))))
            continue
        coarse = np.arange(0, n, PATH_COARSE)
        dc = o.distances(px[coarse], py[coarse])
        best = min(best, float(np.min(dc)))
        j = np.minimum(np.rint(np.arange(n) / PATH_COARSE).astype(np.intp), len(coarse) - 1)
        sx, sy = px[coarse][j], py[coarse][j]
        cand = dc[j] - np.hypot(px - sx, py - sy) < best
        if cand.any():
            best = min(best, float(np.min(o.distances(px[cand], py[cand]))))
    return best


def _nearest_first(world: KnownWorld, xs: np.ndarray, ys: np.ndarray) -> Iterator[tuple[int, float]]:
    """(obstacle, distance from its box to the nearest sample), walls first (0), then nearest first.

    An obstacle is never nearer to a sample than its box, so once that distance reaches the best clearance
    found no obstacle left can beat it. 10,000 obstacles along 10,000 samples: one STRtree query, not
    10,000 masks over the samples.
    """
    b = world.boxes
    finite = np.asarray(np.isfinite(b).all(axis=1))
    for i in np.flatnonzero(~finite).tolist():
        yield i, 0.0
    idx = np.flatnonzero(finite)
    if not len(idx):
        return
    tree = STRtree(shapely.points(xs, ys))
    rects = shapely.box(b[idx, 0], b[idx, 1], b[idx, 2], b[idx, 3])
    (which, _), gap = tree.query_nearest(rects, return_distance=True, all_matches=False)
    order = np.argsort(gap, kind="stable")
    yield from zip(idx[which[order]].tolist(), gap[order].tolist(), strict=True)


class _Plant:
    """The simulated vehicle: eq. 3.22 integrated exactly, commands applied T_d after they are issued."""

    def __init__(self, state: VehicleState, speed_m_s: float, delay_s: float, step_s: float) -> None:
        self.state = state
        self.speed = speed_m_s
        self.line = DelayLine()
        self.delay = delay_s
        self.step = step_s
        n = delay_s / step_s
        self.ticks = int(round(n)) if abs(n - round(n)) < 1e-9 else -1  # delay as whole ticks, if it is
        self.queue: deque[float] = deque([0.0] * max(self.ticks, 0))

    def advance(self, t_s: float, omega_cmd_rad_s: float) -> VehicleState:
        """Issue omega_cmd at t and fly to t + tau."""
        if self.ticks >= 0:
            self.queue.append(omega_cmd_rad_s)
            self.state = arc(self.state, self.queue.popleft(), self.step, self.speed)
        else:
            self.line = self.line.issue(t_s, omega_cmd_rad_s, self.delay)
            self.state, self.line = self.line.advance(self.state, t_s, t_s + self.step, self.speed)
        return self.state


class Knowledge(Protocol):
    """A world model that changes in flight (chapter 6): what the supervisor may know at time t."""

    def initial_world(self, state: VehicleState) -> KnownWorld:
        """The world known at the start, sensed from the initial state."""
        ...

    def update(self, state: VehicleState, t_s: float) -> KnownWorld | None:
        """A new known world when the knowledge changed since the last call, else None."""
        ...


def knowledge_for(scenario: Scenario) -> Knowledge | None:
    """The world model a scenario's `sensing` block asks for: none (the known world), the thesis' object-level
    sensor (ShadowMapping), or the simulated lidar (`model: ranges`, docs/range_sensing.md)."""
    sen = scenario.sensing
    if sen is None:
        return None
    cell = scenario.world().cell_m
    if sen.model == "ranges":
        from avoidd.mapping.lidar_knowledge import LidarKnowledge

        return LidarKnowledge(scenario.obstacles, sen.lidar(), scenario.limits, world_cell_m=cell)
    from avoidd.mapping import ShadowMapping

    return ShadowMapping(scenario.obstacles, sen.range_m, cell_m=cell)


def simulate(
    scenario: Scenario, supervisor: Supervisor | None = None, knowledge: Knowledge | None = None
) -> SimulationResult:
    """Fly the scenario to its target or to max_time_s; one row per step tau.

    With `knowledge`, the supervisor avoids what the knowledge model returns
    (e.g. shadow-mapped approximations); clearance and collision are still
    measured against the scenario's real obstacles.
    """
    lim = scenario.track_limits
    wl = scenario.wind_limits
    world = scenario.world()
    if knowledge is None:
        knowledge = knowledge_for(scenario)
    known = knowledge.initial_world(scenario.start) if knowledge is not None else world
    margins = None if wl is None else wl.margins
    sup = supervisor or Supervisor(
        known, lim, scenario.target, arrival_radius_m=scenario.arrival_radius_m, wind=margins
    )
    pilot = None
    if supervisor is None and scenario.mission == "route":
        # the route mission (#11): a known world no route can reach is bad input; a mapped one learns
        pilot = scenario_pilot(scenario, known, strict=knowledge is None, mapping=knowledge)
        sup = sup.with_mission(pilot.mission)
    tau = lim.step_s
    n_max = int(math.floor(scenario.max_time_s / tau + 1e-9))
    state = scenario.start
    plant = _Plant(state, lim.speed_m_s, lim.delay_s, tau)
    windy = None if wl is None else WindPlant(state, wl, scenario.wind_seed, n_max)
    extra: tuple[list[float], ...] = ([], [], [], [])  # course, wind_x, wind_y, heading_rate
    s = sup.initial_state()
    ts: list[float] = []
    xs: list[float] = []
    ys: list[float] = []
    ths: list[float] = []
    modes: list[Mode] = []
    cmds: list[float] = []
    tx, ty = scenario.target
    r2 = scenario.arrival_radius_m**2
    reached = False
    step = sup.step
    advance = plant.advance
    t0 = time.perf_counter()
    for k in range(n_max + 1):
        t = k * tau
        new_world = None
        if knowledge is not None and k > 0:
            new_world = knowledge.update(state, t)
            if new_world is not None:
                sup = sup.with_world(new_world)
                step = sup.step
                s = sup.forget_neighbourhood(s)
        s, d = step(s, state, t)
        if pilot is not None:
            mission = pilot.after_tick(d, t, new_world, state)
            if mission is not None:
                sup = sup.with_mission(mission)
                step = sup.step
        x, y, th = state
        ts.append(t)
        xs.append(x)
        ys.append(y)
        if windy is not None:  # the state is the ground track; the trajectory keeps the heading too
            ths.append(windy.theta)
            wx, wy = windy.wind_at(t)
            for col, v in zip(extra, (th, wx, wy, windy.need), strict=True):
                col.append(v)
        else:
            ths.append(th)
        modes.append(d.mode)
        cmds.append(d.omega_cmd_rad_s)
        if (tx - x) ** 2 + (ty - y) ** 2 <= r2:
            reached = True
            break
        if k == n_max:
            break
        if windy is not None:
            windy.advance(t, d.omega_cmd_rad_s)
            state = windy.measured()
        else:
            state = advance(t, d.omega_cmd_rad_s)
    wall = time.perf_counter() - t0
    ticks_in = Counter(modes[:-1])  # every row but the last lasts one step
    mode_time = {m.value: ticks_in[m] * tau for m in Mode}
    transitions = sum(1 for a, b in pairwise(modes) if a is not b)
    min_clear = path_clearance_m(world, np.asarray(xs), np.asarray(ys))
    traj = Trajectory(tuple(ts), tuple(xs), tuple(ys), tuple(ths), tuple(modes), tuple(cmds), *map(tuple, extra))
    return SimulationResult(
        scenario,
        traj,
        reached,
        min_clear <= 0.0,
        min_clear,
        ts[-1],
        mode_time,
        transitions,
        s.degraded_ticks,
        wall,
        knowledge,
        "route" if pilot is not None else "point_and_go",
        pilot.log if pilot is not None else (),
        tuple(pilot.routes) if pilot is not None else (),
    )
