"""Plots in the style of the thesis' figures (chapter 7).

Normal flight is a solid blue line, avoidance maneuvers a dashed red line,
obstacles grey, the start a star with an arrow along the initial heading, the
target a triangle inside its dotted arrival circle; in a partially known world
the sensing disc at the start and at the end (purple, dashed) and the final
known approximations (cyan, dash-dotted). matplotlib is imported here only,
with the non-interactive Agg backend.

Obstacles are drawn as one collection per kind and the legend sits below the
axes, placed without a search: a world of 10,000 obstacles draws about as
fast as one of 10 (benchmarks/bench_cli.py).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from avoidd.geometry.obstacles import Circle, Obstacle, Polygon, Spline, Wall

if TYPE_CHECKING:
    from avoidd.offline.simulate import SimulationResult

OBSTACLE_STYLE: dict[str, Any] = {"facecolor": "0.82", "edgecolor": "0.25", "linewidth": 1.2, "zorder": 1}
View = tuple[float, float, float, float]


def draw_obstacles(ax: Any, obstacles: Sequence[Obstacle], view: View, label: str | None = "obstacle") -> None:
    """Every obstacle, one collection per kind (polygons and closed splines, circles, open curves); walls,
    which are few, as hatched half planes reaching past `view`."""
    import matplotlib.patches as mpatches
    from matplotlib.collections import LineCollection, PatchCollection, PolyCollection

    rings: list[Sequence[tuple[float, float]]] = []
    discs: list[Any] = []
    curves: list[Sequence[tuple[float, float]]] = []
    walls: list[Wall] = []
    for o in obstacles:
        if isinstance(o, Polygon):
            rings.append(o.points)
        elif isinstance(o, Circle):
            discs.append(mpatches.Circle(o.center, o.radius))
        elif isinstance(o, Spline):
            (rings if o.closed else curves).append(o.polyline)
        elif isinstance(o, Wall):
            walls.append(o)
    for art in (
        PolyCollection(rings, closed=True, **OBSTACLE_STYLE) if rings else None,
        PatchCollection(discs, **OBSTACLE_STYLE) if discs else None,
        LineCollection(curves, colors="0.25", linewidths=2.0, zorder=1) if curves else None,
    ):
        if art is not None:
            art.set_label(label)
            label = None  # one legend entry for the obstacles
            ax.add_collection(art, autolim=False)
    x0, y0, x1, y1 = view
    extent = 2.0 * max(x1 - x0, y1 - y0) + 1.0
    for w in walls:
        ring = list(w.shape(extent).exterior.coords)
        ax.add_patch(mpatches.Polygon(ring, closed=True, hatch="//", label=label, **OBSTACLE_STYLE))
        label = None


def _draw_obstacle(ax: Any, o: Obstacle, view: View) -> None:
    """One obstacle (the replay's plot draws them so); draw_obstacles draws many at once."""
    draw_obstacles(ax, [o], view, label=None)


def _grow(view: View, b: View, pad: float) -> View:
    return (min(view[0], b[0] - pad), min(view[1], b[1] - pad), max(view[2], b[2] + pad), max(view[3], b[3] + pad))


def _gap(a: View, b: View) -> float:
    """The distance between two boxes (0 when they overlap)."""
    return math.hypot(max(a[0] - b[2], b[0] - a[2], 0.0), max(a[1] - b[3], b[1] - a[3], 0.0))


def plot_view(result: SimulationResult, known: Sequence[object | None] = ()) -> View:
    """The box drawn: the flight, the target's arrival circle, every bounded obstacle and known approximation
    near the flight, whole (so that none runs off the axes), and the part of each wall nearest the flight;
    8 % margins. Near: within the flight's own size (at least 4 r_c) of its box; farther ones are drawn
    where they fall in the box, which a world of thousands would otherwise shrink the flight to a corner of."""
    sc = result.scenario
    tr = result.trajectory
    xs = list(tr.x) + [sc.target[0]]
    ys = list(tr.y) + [sc.target[1]]
    span = max(max(xs) - min(xs), max(ys) - min(ys), 1.0)
    pad = 0.08 * span
    flight = (min(xs), min(ys), max(xs), max(ys))
    reach = max(span, 4.0 * sc.limits.turn_radius_m)
    view = (min(xs) - pad, min(ys) - pad, max(xs) + pad, max(ys) + pad)
    r = sc.arrival_radius_m
    view = _grow(view, (sc.target[0] - r, sc.target[1] - r, sc.target[0] + r, sc.target[1] + r), 0.0)
    cx, cy = 0.5 * (view[0] + view[2]), 0.5 * (view[1] + view[3])
    for o in sc.obstacles:
        b = o.bounds
        if all(math.isfinite(v) for v in b):
            if _gap(b, flight) <= reach:
                view = _grow(view, b, pad)
        elif isinstance(o, Wall):
            # A wall is unbounded: take in the part of it nearest the flight, and a margin beyond.
            _, qx, qy = o.nearest(cx, cy)
            qx, qy = qx + 2 * pad * o.normal[0], qy + 2 * pad * o.normal[1]
            view = _grow(view, (qx, qy, qx, qy), pad)
    for i, g in enumerate(known):
        if g is not None and i < len(sc.obstacles) and not isinstance(sc.obstacles[i], Wall):
            gx0, gy0, gx1, gy1 = (float(v) for v in g.bounds)  # type: ignore[attr-defined]
            if _gap((gx0, gy0, gx1, gy1), flight) <= reach:
                view = _grow(view, (gx0, gy0, gx1, gy1), pad)
    return view


def _draw_known(ax: Any, sc: Any, known: Sequence[object | None]) -> None:
    """The final known approximations' outlines, one collection."""
    from matplotlib.collections import LineCollection

    outlines = []
    for i, g in enumerate(known):
        if g is None or isinstance(sc.obstacles[i], Wall):
            continue
        for part in getattr(g, "geoms", [g]):
            ext = getattr(part, "exterior", None)
            if ext is not None:
                outlines.append(list(ext.coords))
    if outlines:
        lc = LineCollection(outlines, colors="cyan", linestyles="-.", linewidths=1.4, zorder=2)
        lc.set_label("known obstacle (final)")
        ax.add_collection(lc, autolim=False)


def _draw_start_and_target(ax: Any, result: SimulationResult, view: View) -> None:
    """The start with its heading, the target with its arrival circle, and in a mapped world the sensing disc."""
    import matplotlib.patches as mpatches

    sc = result.scenario
    x, y, th = sc.start.x_m, sc.start.y_m, sc.start.heading_rad
    arrow = 0.1 * max(view[2] - view[0], view[3] - view[1])
    ax.plot([x], [y], marker="*", markersize=16, color="black", zorder=4, linestyle="none", label="start")
    ax.annotate(
        "",
        xy=(x + arrow * math.cos(th), y + arrow * math.sin(th)),
        xytext=(x, y),
        arrowprops={"arrowstyle": "-|>", "color": "black", "linewidth": 1.4},
        zorder=4,
    )
    tx, ty = sc.target
    ax.plot([tx], [ty], marker="^", markersize=12, color="green", zorder=4, linestyle="none", label="target")
    ax.add_patch(
        mpatches.Circle(
            (tx, ty), sc.arrival_radius_m, fill=False, edgecolor="green", linestyle=":", linewidth=1.2, zorder=4,
            label=f"arrival radius {sc.arrival_radius_m:g} m",
        )
    )  # fmt: skip
    if sc.sensing is not None:
        tr = result.trajectory
        label: str | None = f"sensing disc {sc.sensing.range_m:g} m (start, end)"
        for px, py in ((x, y), (tr.x[-1], tr.y[-1])):
            ax.add_patch(
                mpatches.Circle(
                    (px, py), sc.sensing.range_m, fill=False, edgecolor="tab:purple", linestyle="--",
                    linewidth=0.9, alpha=0.7, zorder=2, label=label,
                )
            )  # fmt: skip
            label = None


def plot_result(
    result: SimulationResult, path: str | Path, title: str | None = None, known: Sequence[object | None] = ()
) -> None:
    """Write the flight of `result` to a PNG at `path` (result_figure's figure)."""
    import matplotlib.pyplot as plt

    fig = result_figure(result, title, known)
    fig.savefig(path, bbox_inches="tight", pad_inches=0.15)  # no blank band where the aspect leaves room
    plt.close(fig)


def result_figure(result: SimulationResult, title: str | None = None, known: Sequence[object | None] = ()) -> Any:
    """The flight of `result` as a matplotlib Figure (the caller closes it).

    `title` is the first line of the title (default: the scenario's name); the outcome is the second.
    `known`: the final known approximations (shapely geometries) of a mapped world.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    sc = result.scenario
    tr = result.trajectory
    view = plot_view(result, known)
    fig, ax = plt.subplots(figsize=(7.0, 7.6), dpi=110)
    draw_obstacles(ax, sc.obstacles, view)
    _draw_known(ax, sc, known)
    from avoidd.offline.plot_ranges import draw_range_knowledge

    draw_range_knowledge(ax, result.knowledge)  # a range sensor's knowledge, when the flight had one
    # Split the trajectory into runs of normal flight and of avoidance.
    start = 0
    n = len(tr)
    labelled = {False: False, True: False}
    for i in range(1, n + 1):
        if i == n or tr.mode[i].avoiding != tr.mode[start].avoiding:
            avoiding = tr.mode[start].avoiding
            seg = slice(start, min(i + 1, n))
            ax.plot(
                tr.x[seg],
                tr.y[seg],
                color="red" if avoiding else "blue",
                linestyle="--" if avoiding else "-",
                linewidth=1.6,
                zorder=3,
                label=None if labelled[avoiding] else ("avoidance maneuver" if avoiding else "mission controller"),
            )
            labelled[avoiding] = True
            start = i
    for k, route in enumerate(getattr(result, "routes", ())):  # the route mission's plans (#11), the first dotted
        rx, ry = route.sample(max(route.length_m / 400.0, 1e-3))
        ax.plot(rx, ry, color="0.45", linestyle=":" if k == 0 else "-", linewidth=0.9, zorder=2,
                label=None if k else "planned route")  # fmt: skip
    _draw_start_and_target(ax, result, view)
    ax.set_xlim(view[0], view[2])
    ax.set_ylim(view[1], view[3])
    ax.set_aspect("equal")
    ax.set_xlabel("x east [m]")
    ax.set_ylabel("y north [m]")
    status = "reached" if result.reached else "not reached"
    if result.collided:
        status += ", COLLISION"
    heading = f"{title or sc.name}\n{status}, {result.time_s:.1f} s, min clearance {result.min_clearance_m:.0f} m"
    if sc.wind is not None:
        _draw_wind(ax, sc, view, tr.x, tr.y)
        heading += f"\nground track in {sc.wind.describe()}"
    ax.set_title(heading, fontsize=10)
    ax.grid(True, linewidth=0.3)
    # Below the axes and their x label (a fixed 40 points, whatever the axes' height), in rows of three:
    # nothing to search, nothing covered.
    from matplotlib.transforms import offset_copy

    below = offset_copy(ax.transAxes, fig=fig, y=-40.0, units="points")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, 0.0), bbox_transform=below, ncol=3, fontsize=8, frameon=False)
    fig.tight_layout()
    return fig


def _draw_wind(
    ax: object, sc: object, view: tuple[float, float, float, float], xs: Sequence[float], ys: Sequence[float]
) -> None:
    """An arrow the way the air mass moves, labelled the meteorological way, in the corner farthest from the flight."""
    wind = sc.wind  # type: ignore[attr-defined]
    speed = wind.speed_m_s
    if speed <= 0.0:
        return
    x0, y0, x1, y1 = view
    size = 0.08 * max(x1 - x0, y1 - y0)
    corners = [(x0 + 1.3 * size, y1 - 1.3 * size), (x1 - 1.3 * size, y1 - 1.3 * size)]
    corners += [(x0 + 1.3 * size, y0 + 2.0 * size), (x1 - 1.3 * size, y0 + 2.0 * size)]
    step = max(1, len(xs) // 500)
    pts = list(zip(xs[::step], ys[::step], strict=True)) + [sc.target]  # type: ignore[attr-defined]
    bx, by = max(corners, key=lambda c: min(math.hypot(c[0] - px, c[1] - py) for px, py in pts))
    ux, uy = wind.east_m_s / speed, wind.north_m_s / speed
    ax.annotate(  # type: ignore[attr-defined]
        "",
        xy=(bx + size * ux, by + size * uy),
        xytext=(bx - size * ux, by - size * uy),
        arrowprops={"arrowstyle": "-|>", "color": "darkorange", "linewidth": 2.0},
        zorder=5,
    )
    ax.text(  # type: ignore[attr-defined]
        bx, by - 1.25 * size, f"{speed:.0f} m/s from {wind.from_deg:03.0f}", color="darkorange", ha="center", fontsize=8
    )
