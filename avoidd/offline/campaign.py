"""Monte Carlo safety campaigns: many random worlds, flown headless, each checked independently.

Each world satisfies the thesis' assumptions (avoidd.offline.worldgen: theorem 3's
separation, viable initial maneuvers, the target clear of every hull), is
flown by `simulate` (with shadow mapping when it has a sensing block), and
its trajectory is checked by the swept-segment test of avoidd.offline.verify, which
shares no distance code with the supervisor. A collision by either measure
fails the campaign; a world that is not reached is reported and written out
too, as a scenario file that reproduces it with ``avoidd simulate``.

The worlds of a campaign are a pure function of (seed, index, kind), so a
chunk of them can run anywhere: in local processes (the default) or on a
Dask cluster (``--scheduler ADDRESS``); see avoidd.offline.campaign_report for what
is written.

With ``--wind MAX_M_S`` every world is flown in its own wind (avoidd.offline.worldgen.random_wind:
steady up to min(MAX, 0.4 U), gusts within their bound) by the wind's supervisor (docs/wind.md);
each outcome also records the wind, the degraded ticks, and the largest heading rate the ground
track needed as a share of omega_max (at most 1 by the derivation).

>>> [ (s.vehicle, s.sensing) for s in world_specs(3, 0, "mixed")]
[('aircraft', False), ('fast_uav', False), ('copter', False)]
"""

from __future__ import annotations

import math
import os
import random
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import asdict, dataclass, replace
from typing import Any

from avoidd.errors import InputError
from avoidd.files.scenario import Scenario, parse_scenario
from avoidd.offline.simulate import SimulationResult, knowledge_for, simulate
from avoidd.offline.verify import swept_clearance
from avoidd.offline.worldgen import VEHICLES, random_valid_doc

KINDS = ("known", "sensing", "mixed", "ranges")
WALL_SHARE = 0.25  # a quarter of the worlds get a wall (a half plane) beside their path


@dataclass(frozen=True)
class WorldSpec:
    """Which world to draw: campaign index, worldgen seed, vehicle, wall, sensing; max_time_s scaled by time_scale."""

    index: int
    seed: int
    vehicle: str
    wall: bool
    sensing: bool
    time_scale: float = 1.0
    wind_max_m_s: float | None = None  # --wind: the world's steady wind is drawn up to this (and 0.4 U)
    model: str = "objects"  # the sensing model when sensing: objects (the thesis') or ranges (a lidar)


@dataclass(frozen=True)
class WorldOutcome:
    """One flown world's figures (plain data, cheap to send between processes)."""

    index: int
    name: str
    vehicle: str
    sensing: bool
    wall: bool
    n_obstacles: int
    model: str  # "known", or the sensing model: "objects" or "ranges"
    reached: bool
    collided: bool  # by the simulator's own measure or by the independent swept check
    swept_clearance_m: float  # the independent check's clearance (<= 0 is a collision)
    min_clearance_m: float  # the simulator's sampled clearance
    clearance_over_eps: float  # swept clearance / tolerance eps: comparable across vehicles
    time_s: float
    detour_ratio: float
    avoidance_share: float  # share of flight time in AVOID_LEFT / AVOID_RIGHT
    steps: int
    tick_ms: float  # mean wall time per tick (supervisor + mapping + plant)
    wind_m_s: float = 0.0  # the steady wind (0 in calm air)
    gust_m_s: float = 0.0
    wind_share: float = 0.0  # steady wind / airspeed
    heading_rate_share: float = math.nan  # largest heading rate the track needed / omega_max (wind only)
    degraded_ticks: int = 0  # ticks where no command kept a maneuver viable (0 by theorem 1)
    error: str = ""  # an exception raised while flying: a finding, reported, never swallowed
    doc: dict | None = None  # the scenario document, kept only for failures

    @property
    def failed(self) -> bool:
        return self.collided or not self.reached or bool(self.error)


def world_specs(
    n: int, seed: int, kind: str, time_scale: float = 1.0, wind_max_m_s: float | None = None
) -> list[WorldSpec]:
    """The campaign's worlds: vehicles in turn; sensing per `kind` (mixed: every other round of three; ranges: all
    through the simulated lidar, docs/range_sensing.md)."""
    if kind not in KINDS:
        raise InputError("--kind", f"must be one of {', '.join(KINDS)}, got {kind!r}")
    if wind_max_m_s is not None and not (math.isfinite(wind_max_m_s) and wind_max_m_s >= 0.0):
        raise InputError("--wind", f"must be a non-negative wind speed in m/s, got {wind_max_m_s!r}")
    names = tuple(VEHICLES)
    out = []
    for i in range(n):
        rng = random.Random(f"campaign-{seed}-{i}")
        sensing = kind in ("sensing", "ranges") or (kind == "mixed" and (i // len(names)) % 2 == 1)
        model = "ranges" if kind == "ranges" else "objects"
        wall = rng.random() < WALL_SHARE
        out.append(WorldSpec(i, seed + i, names[i % len(names)], wall, sensing, time_scale, wind_max_m_s, model))
    return out


def build_world(spec: WorldSpec) -> tuple[dict, Scenario]:
    """The scenario document and the scenario of `spec` (deterministic)."""
    doc, sc = random_valid_doc(
        spec.seed, spec.vehicle, wall=spec.wall, sensing=spec.sensing, wind_max_m_s=spec.wind_max_m_s, model=spec.model
    )
    if spec.time_scale != 1.0:
        doc = {**doc, "max_time_s": doc["max_time_s"] * spec.time_scale}
        sc = parse_scenario(doc, doc["name"])
    return doc, sc


def fly(sc: Scenario) -> tuple[SimulationResult, Any]:
    """Fly headless: through the world model its sensing block asks for (as ``avoidd simulate``)."""
    knowledge = knowledge_for(sc)
    if knowledge is None:
        return simulate(sc), None
    return simulate(sc, knowledge=knowledge), knowledge


def run_world(spec: WorldSpec) -> WorldOutcome:
    """Draw, fly and check one world."""
    doc, sc = build_world(spec)
    base: dict[str, Any] = dict(
        index=spec.index,
        name=sc.name,
        vehicle=spec.vehicle,
        sensing=spec.sensing,
        wall=spec.wall,
        n_obstacles=len(sc.obstacles),
        wind_m_s=0.0 if sc.wind is None else sc.wind.speed_m_s,
        gust_m_s=0.0 if sc.wind is None else sc.wind.gust_m_s,
        wind_share=0.0 if sc.wind is None else sc.wind.speed_m_s / sc.limits.speed_m_s,
        model=spec.model if spec.sensing else "known",
    )
    try:
        result, _ = fly(sc)
    except Exception as e:  # noqa: BLE001 - any exception while flying is a finding: report it with the world
        nan = math.nan
        return WorldOutcome(
            **base,
            reached=False,
            collided=False,
            swept_clearance_m=nan,
            min_clearance_m=nan,
            clearance_over_eps=nan,
            time_s=nan,
            detour_ratio=nan,
            avoidance_share=nan,
            steps=0,
            tick_ms=nan,
            error=f"{type(e).__name__}: {e}",
            doc=doc,
        )
    swept, _ = swept_clearance(sc, result.trajectory)
    s = result.summary()
    avoiding = sum(v for k, v in result.mode_time_s.items() if k.startswith("avoid_"))
    steps = len(result.trajectory)
    collided = result.collided or swept <= 0.0
    detour = s["detour_ratio"]
    out = WorldOutcome(
        **base,
        reached=result.reached,
        collided=collided,
        swept_clearance_m=swept,
        min_clearance_m=result.min_clearance_m,
        clearance_over_eps=swept / sc.limits.tolerance_m,
        time_s=result.time_s,
        detour_ratio=float(detour) if isinstance(detour, (int, float)) else math.nan,
        avoidance_share=avoiding / result.time_s if result.time_s > 0 else 0.0,
        steps=steps,
        tick_ms=1e3 * result.wall_time_s / max(steps, 1),
        heading_rate_share=(
            max(result.trajectory.heading_rate, default=0.0) / sc.limits.max_turn_rate_rad_s
            if sc.wind is not None
            else math.nan
        ),
        degraded_ticks=result.degraded_ticks,
    )
    return replace(out, doc=doc) if out.failed else out


def run_chunk(specs: Sequence[WorldSpec]) -> list[WorldOutcome]:
    """A worker's unit of work: several worlds, so that scheduling costs little per world."""
    return [run_world(s) for s in specs]


def chunks(specs: Sequence[WorldSpec], workers: int) -> list[list[WorldSpec]]:
    """About eight chunks per worker (a balanced load), of at most 25 worlds (a lively progress bar)."""
    size = max(1, min(25, math.ceil(len(specs) / (8 * max(workers, 1)))))
    return [list(specs[i : i + size]) for i in range(0, len(specs), size)]


def run_local(parts: list[list[WorldSpec]], workers: int) -> Iterator[list[WorldOutcome]]:
    """Chunks on a pool of local processes (in this process when workers == 1), as they finish."""
    if workers <= 1:
        for p in parts:
            yield run_chunk(p)
        return
    with ProcessPoolExecutor(max_workers=workers) as pool:
        futures = [pool.submit(run_chunk, p) for p in parts]
        try:
            for f in as_completed(futures):
                yield f.result()
        finally:
            for f in futures:
                f.cancel()


def run_dask(parts: list[list[WorldSpec]], address: str) -> Iterator[list[WorldOutcome]]:
    """Chunks on the Dask distributed cluster whose scheduler is at `address`, as they finish."""
    try:
        from distributed import Client
        from distributed import as_completed as dask_completed
    except ImportError:
        raise InputError("--scheduler", "needs dask.distributed: pip install 'avoidd[dask]'") from None
    try:
        client = Client(address, timeout="10s")
    except (OSError, TimeoutError) as e:
        raise InputError("--scheduler", f"cannot reach the Dask scheduler at {address}: {e}") from None
    with client:
        futures = client.map(run_chunk, parts, pure=False)
        for f in dask_completed(futures):
            yield f.result()


def run_campaign(
    specs: Sequence[WorldSpec],
    workers: int | None = None,
    scheduler: str | None = None,
    progress: Callable[[int], None] | None = None,
) -> list[WorldOutcome]:
    """Every world of `specs` flown and checked, in index order; `progress(k)` after each chunk of k worlds."""
    workers = workers or os.cpu_count() or 1
    parts = chunks(specs, workers)
    stream = run_dask(parts, scheduler) if scheduler else run_local(parts, workers)
    out: list[WorldOutcome] = []
    for done in stream:
        out.extend(done)
        if progress is not None:
            progress(len(done))
    return sorted(out, key=lambda o: o.index)


def outcome_row(o: WorldOutcome) -> dict[str, Any]:
    """One row of worlds.csv."""
    row = asdict(o)
    row.pop("doc")
    return row
