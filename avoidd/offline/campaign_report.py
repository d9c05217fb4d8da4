"""What a campaign writes to its directory: summary.json, worlds.csv, a table, histograms, worst cases, failures.

DIR/summary.json         the figures (collisions, arrival rate, clearance, detour, avoidance, tick latency)
DIR/worlds.csv           one row per world
DIR/histograms.png       clearance / eps, detour ratio, share of time avoiding, wall time per tick
                         (with --wind also the steady wind / U and the heading rate needed / omega_max)
DIR/worst/<name>.png     the worlds of least clearance (and the first failures) drawn with plot_result
DIR/failures/<name>.yaml each failing world (collision, not reached, error) as a scenario file:
                         ``avoidd simulate DIR/failures/<name>.yaml`` flies it again
"""

from __future__ import annotations

import csv
import json
import math
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from avoidd.offline.campaign import WorldOutcome, WorldSpec, build_world, fly, outcome_row, run_campaign, world_specs

WORST_PLOTS = 3


def _stats(values: Sequence[float], digits: int = 3) -> dict[str, float | None]:
    v = np.asarray([x for x in values if math.isfinite(x)], dtype=float)
    if v.size == 0:
        return {
            "n": 0,
            "min": None,
            "p1": None,
            "p5": None,
            "p50": None,
            "p95": None,
            "p99": None,
            "max": None,
            "mean": None,
        }
    q = np.percentile(v, [1, 5, 50, 95, 99])
    return {
        "n": int(v.size),
        "min": round(float(v.min()), digits),
        "p1": round(float(q[0]), digits),
        "p5": round(float(q[1]), digits),
        "p50": round(float(q[2]), digits),
        "p95": round(float(q[3]), digits),
        "p99": round(float(q[4]), digits),
        "max": round(float(v.max()), digits),
        "mean": round(float(v.mean()), digits),
    }


def _group(outcomes: Sequence[WorldOutcome]) -> dict[str, Any]:
    n = len(outcomes)
    reached = sum(o.reached for o in outcomes)
    return {
        "worlds": n,
        "collisions": sum(o.collided for o in outcomes),
        "errors": sum(bool(o.error) for o in outcomes),
        "degraded_ticks": sum(o.degraded_ticks for o in outcomes),
        "reached": reached,
        "arrival_rate": round(reached / n, 4) if n else None,
        "swept_clearance_m": _stats([o.swept_clearance_m for o in outcomes]),
        "clearance_over_eps": _stats([o.clearance_over_eps for o in outcomes]),
    }


def summarize(outcomes: Sequence[WorldOutcome], meta: dict[str, Any]) -> dict[str, Any]:
    """The campaign's figures, overall and per vehicle and per kind of world."""
    out: dict[str, Any] = dict(meta)
    out.update(_group(outcomes))
    out["detour_ratio"] = _stats([o.detour_ratio for o in outcomes if o.reached])  # of the flights that arrived
    out["avoidance_share"] = _stats([o.avoidance_share for o in outcomes])
    out["tick_wall_ms"] = _stats([o.tick_ms for o in outcomes], 4)
    out["steps"] = int(sum(o.steps for o in outcomes))
    if meta.get("wind_max_m_s") is not None:
        out["wind"] = {
            "steady_over_airspeed": _stats([o.wind_share for o in outcomes]),
            "steady_m_s": _stats([o.wind_m_s for o in outcomes]),
            "gust_m_s": _stats([o.gust_m_s for o in outcomes]),
            "heading_rate_needed_over_omega_max": _stats([o.heading_rate_share for o in outcomes]),
        }
    vehicles = sorted({o.vehicle for o in outcomes})
    out["by_vehicle"] = {v: _group([o for o in outcomes if o.vehicle == v]) for v in vehicles}
    out["by_kind"] = {
        k: _group(g)
        for k, g in (
            ("known", [o for o in outcomes if not o.sensing]),
            ("sensing", [o for o in outcomes if o.sensing and o.model != "ranges"]),
            ("ranges", [o for o in outcomes if o.model == "ranges"]),
            ("with_wall", [o for o in outcomes if o.wall]),
        )
        if g
    }
    out["failures"] = [
        {"name": o.name, "reached": o.reached, "collided": o.collided, "error": o.error} for o in outcomes if o.failed
    ]
    out["least_clearance"] = [
        {
            "name": o.name,
            "clearance_over_eps": round(o.clearance_over_eps, 4),
            "swept_clearance_m": round(o.swept_clearance_m, 3),
        }
        for o in _worst(outcomes, 10)
    ]
    return out


def _worst(outcomes: Sequence[WorldOutcome], k: int) -> list[WorldOutcome]:
    flown = [o for o in outcomes if math.isfinite(o.clearance_over_eps)]
    return sorted(flown, key=lambda o: o.clearance_over_eps)[:k]


def table(s: dict[str, Any]) -> str:
    """The printed table: one line per vehicle and kind, then the totals."""
    lines = [
        f"{'group':<12}{'worlds':>8}{'collisions':>12}{'errors':>8}{'arrival':>9}{'min clr/eps':>13}"
        f"{'p5 clr/eps':>12}{'p50 clr/eps':>13}"
    ]

    def row(name: str, g: dict[str, Any]) -> str:
        c = g["clearance_over_eps"]
        fmt = lambda v: "-" if v is None else f"{v:.2f}"  # noqa: E731
        rate = "-" if g["arrival_rate"] is None else f"{100 * g['arrival_rate']:.1f}%"
        return (
            f"{name:<12}{g['worlds']:>8}{g['collisions']:>12}{g['errors']:>8}{rate:>9}{fmt(c['min']):>13}"
            f"{fmt(c['p5']):>12}{fmt(c['p50']):>13}"
        )

    for v, g in s["by_vehicle"].items():
        lines.append(row(v, g))
    for k, g in s["by_kind"].items():
        lines.append(row(k, g))
    lines.append(row("all", s))
    d, a, t = s["detour_ratio"], s["avoidance_share"], s["tick_wall_ms"]
    num = lambda v, f=".3f", k=1.0: "-" if v is None else f"{k * v:{f}}"  # noqa: E731
    pct = lambda v: "-" if v is None else f"{100.0 * v:.1f} %"  # noqa: E731  (summary.json keeps the fraction)
    lines.append(
        f"detour ratio p50 {num(d['p50'])}, p95 {num(d['p95'])}, max {num(d['max'])}; "
        f"time avoiding p50 {pct(a['p50'])}, p95 {pct(a['p95'])}; "
        f"wall time per tick mean {num(t['mean'], '.3g')} ms, p99 {num(t['p99'], '.3g')} ms, "
        f"max {num(t['max'], '.3g')} ms"
    )
    if "wind" in s:
        w = s["wind"]
        lines.append(
            f"wind: steady / U p50 {w['steady_over_airspeed']['p50']}, max {w['steady_over_airspeed']['max']}; "
            f"gusts max {w['gust_m_s']['max']} m/s; heading rate needed / omega_max max "
            f"{w['heading_rate_needed_over_omega_max']['max']}; degraded ticks {s['degraded_ticks']}"
        )
    lines.append(
        f"{s['worlds']} worlds, {s['steps']} ticks ({s['degraded_ticks']} with no viable maneuver in the supervisor's "
        f"world) in {s['wall_time_s']:.1f} s on {s['runner']}"
    )
    return "\n".join(lines)


def plot_histograms(outcomes: Sequence[WorldOutcome], path: Path) -> None:
    """histograms.png: histogram_figure's figure."""
    import matplotlib.pyplot as plt

    fig = histogram_figure(outcomes)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def histogram_figure(outcomes: Sequence[WorldOutcome]) -> Any:
    """Clearance / eps, detour, time avoiding (%) and tick time, counted in worlds (whole-number ticks)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import FormatStrFormatter, LogLocator, MaxNLocator, NullFormatter

    panels: tuple[tuple[str, str, bool, float], ...] = (  # field, axis label, log scale, factor (% for shares)
        ("clearance_over_eps", "swept clearance / tolerance eps", True, 1.0),
        ("detour_ratio", "detour ratio (flight time / straight line), flights that arrived", False, 1.0),
        ("avoidance_share", "time avoiding (% of flight time)", False, 100.0),
        ("tick_ms", "wall time per tick (ms)", True, 1.0),
    )
    windy = any(o.wind_m_s > 0.0 or o.gust_m_s > 0.0 for o in outcomes)
    if windy:
        panels += (
            ("wind_share", "steady wind / airspeed U", False, 1.0),
            ("heading_rate_share", "largest heading rate the ground track needed / omega_max", False, 1.0),
        )
    fig, axes = plt.subplots(2, len(panels) // 2, figsize=(5.5 * len(panels) // 2, 7.5))
    for ax, (field, label, logx, k) in zip(axes.flat, panels, strict=True):
        v = np.asarray([getattr(o, field) for o in outcomes if o.reached or field != "detour_ratio"], dtype=float)
        v = k * v[np.isfinite(v)]
        ax.yaxis.set_major_locator(MaxNLocator(integer=True))  # counts of worlds: whole numbers
        if logx:
            v = v[v > 0]
        if v.size:
            bins = np.geomspace(v.min(), v.max(), 40) if logx and v.max() > v.min() else 40
            ax.hist(v, bins=bins, color="#4477aa")
            if logx:
                ax.set_xscale("log")
                # 1, 2, 5 per decade as plain numbers: the default labels minor ticks over each other.
                ax.xaxis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
                ax.xaxis.set_major_formatter(FormatStrFormatter("%g"))
                ax.xaxis.set_minor_formatter(NullFormatter())
        ax.set_xlabel(label)
        ax.set_ylabel("worlds")
    if any(o.collided for o in outcomes):
        axes.flat[0].set_title("COLLISIONS FOUND", color="red")
    fig.suptitle(
        f"{len(outcomes)} random {'windy ' if windy else ''}worlds: {sum(o.collided for o in outcomes)} collisions, "
        f"{sum(o.reached for o in outcomes)} reached"
    )
    fig.tight_layout()
    return fig


def _spec_of(o: WorldOutcome, specs: Sequence[WorldSpec]) -> WorldSpec:
    return specs[o.index]


def plot_worst(outcomes: Sequence[WorldOutcome], specs: Sequence[WorldSpec], out: Path) -> list[str]:
    """Fly the least-clearance worlds (and up to three failures) again and draw them."""
    from avoidd.offline.plot import plot_result

    chosen = _worst(outcomes, WORST_PLOTS) + [o for o in outcomes if o.failed and not o.error][:WORST_PLOTS]
    names = []
    seen: set[int] = set()
    for o in chosen:
        if o.index in seen:
            continue
        seen.add(o.index)
        _, sc = build_world(_spec_of(o, specs))
        result, knowledge = fly(sc)
        title = f"{sc.name}: clearance {o.swept_clearance_m:.1f} m = {o.clearance_over_eps:.2f} eps"
        known = getattr(getattr(knowledge, "state", None), "known", ())  # the object-level model's; a range
        # sensor's knowledge is drawn by plot_result itself (avoidd.offline.plot_ranges)
        out.mkdir(parents=True, exist_ok=True)
        plot_result(result, out / f"{sc.name}.png", title=title, known=known)
        names.append(sc.name)
    return names


def write_failures(outcomes: Sequence[WorldOutcome], out: Path) -> list[Path]:
    """Each failing world's scenario document as DIR/failures/<name>.yaml."""
    paths = []
    for o in outcomes:
        if not o.failed or o.doc is None:
            continue
        out.mkdir(parents=True, exist_ok=True)
        p = out / f"{o.name}.yaml"
        why = "collision" if o.collided else (o.error or "not reached")
        header = f"# avoidd campaign failure ({why}); fly it again with: avoidd simulate {p.name}\n"
        p.write_text(header + yaml.safe_dump(o.doc, sort_keys=False), encoding="utf-8")
        paths.append(p)
    return paths


def run(
    n: int,
    seed: int,
    kind: str,
    out_dir: str | Path,
    workers: int | None = None,
    scheduler: str | None = None,
    time_scale: float = 1.0,
    plot: bool = True,
    quiet: bool = False,
    wind_max_m_s: float | None = None,
) -> dict[str, Any]:
    """A whole campaign: fly, check, write DIR's files, print the table; return the summary."""
    from tqdm import tqdm

    from avoidd.errors import InputError

    if n < 1:
        raise InputError("--n", f"must be at least 1, got {n}")
    if workers is not None and workers < 1:
        raise InputError("--workers", f"must be at least 1, got {workers}")
    if not (math.isfinite(time_scale) and time_scale > 0):
        raise InputError("--time-scale", f"must be a positive number, got {time_scale!r}")
    out = Path(out_dir)
    specs = world_specs(n, seed, kind, time_scale, wind_max_m_s)
    t0 = time.perf_counter()
    with tqdm(total=n, unit="world", disable=quiet, smoothing=0.1) as bar:
        outcomes = run_campaign(specs, workers, scheduler, progress=bar.update)
    wall = time.perf_counter() - t0
    import os

    runner = f"dask {scheduler}" if scheduler else f"{workers or os.cpu_count() or 1} local processes"
    meta = {
        "n": n,
        "seed": seed,
        "kind": kind,
        "time_scale": time_scale,
        "wind_max_m_s": wind_max_m_s,
        "runner": runner,
        "wall_time_s": round(wall, 2),
    }
    summary = summarize(outcomes, meta)
    out.mkdir(parents=True, exist_ok=True)
    failures = write_failures(outcomes, out / "failures")
    summary["failure_files"] = [str(p.relative_to(out)) for p in failures]
    with (out / "worlds.csv").open("w", newline="", encoding="utf-8") as f:
        rows = [outcome_row(o) for o in outcomes]
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    if plot:
        plot_histograms(outcomes, out / "histograms.png")
        summary["worst_plots"] = [f"worst/{name}.png" for name in plot_worst(outcomes, specs, out / "worst")]
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")
    print(table(summary))
    print(f"-> {out}" + (f" ({len(failures)} failing worlds in {out / 'failures'})" if failures else ""))
    return summary
