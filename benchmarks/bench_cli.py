"""Benchmark of the command line end to end: does `avoidd simulate` cost grow with the world?

    python benchmarks/bench_cli.py            # 7 runs of each world (about a minute and a half)
    python benchmarks/bench_cli.py --runs 3   # quicker

Two scenario files with the same vehicle (15 m/s, 0.5 rad/s, tau 20 ms), start and target (a 3 km,
200 s flight through a grid of small polygons): one with the 10,000 polygons of a 100 x 100 grid, the
baseline with the 10 of them nearest the flight's line. Each run is `python -m avoidd simulate FILE
--out DIR` in a fresh process, as a user types it: interpreter start, imports, reading the YAML,
building and checking the world, the flight, trajectory.csv, summary.json and plot.png. The two are
run alternately from this process and the ratio of their median wall times is the figure (goal: the
10,000-obstacle world within 2x the 10-obstacle world's); the processes' CPU times beside it are the
steadier figure on a shared machine. Then where the time goes: each phase in this process, CPU time,
median of three (and, for reference, what PyYAML's own C-parsed safe loader takes for the same text,
without the duplicate-key, depth and size checks).
"""

from __future__ import annotations

import argparse
import math
import random
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from avoidd.files.reader import bulk_loading, parse_yaml  # noqa: E402
from avoidd.files.scenario import load_scenario, parse_scenario  # noqa: E402
from avoidd.offline.outputs import write_outputs  # noqa: E402
from avoidd.offline.plot import plot_result  # noqa: E402
from avoidd.offline.simulate import simulate  # noqa: E402

SPEED_M_S, TURN_RAD_S, DELAY_S, STEP_S = 15.0, 0.5, 0.1, 0.02
SIDE = 100  # 100 x 100 polygons
SIZE_M = 8.0  # each within a disc of this radius


def grid_doc(seed: int = 1) -> dict:
    """The 10,000-polygon world: a jittered grid wide enough for a maneuver circle between rows."""
    rng = random.Random(seed)
    rc = SPEED_M_S / TURN_RAD_S
    eps = (DELAY_S + 7 * STEP_S) * SPEED_M_S
    pitch = 2 * (rc + eps) + 2 * rc + 2 * SIZE_M + 10.0
    obstacles = []
    for i in range(SIDE * SIDE):
        cx = (i % SIDE) * pitch + rng.uniform(-5, 5)
        cy = (i // SIDE) * pitch + rng.uniform(-5, 5)
        angles = sorted(rng.uniform(0, 2 * math.pi) for _ in range(rng.randint(3, 7)))
        pts = [[round(cx + SIZE_M * math.cos(a), 3), round(cy + SIZE_M * math.sin(a), 3)] for a in angles]
        obstacles.append({"type": "polygon", "points": pts})
    heading = 0.6
    start = [0.5 * pitch, 0.5 * pitch, heading]
    target = [start[0] + 3000 * math.cos(heading), start[1] + 3000 * math.sin(heading)]
    return {
        "name": f"{len(obstacles)} polygons",
        "vehicle": {"speed_m_s": SPEED_M_S, "max_turn_rate_rad_s": TURN_RAD_S, "delay_s": DELAY_S, "step_s": STEP_S},
        "start": start,
        "target": target,
        "max_time_s": 200.0,
        "obstacles": obstacles,
    }


def nearest_to_line(doc: dict, n: int) -> dict:
    """The same flight among the n polygons nearest its straight line (the baseline world)."""
    (sx, sy, _), (tx, ty) = doc["start"], doc["target"]
    ux, uy = tx - sx, ty - sy
    ln2 = ux * ux + uy * uy

    def off_line(o: dict) -> float:
        cx = sum(p[0] for p in o["points"]) / len(o["points"])
        cy = sum(p[1] for p in o["points"]) / len(o["points"])
        t = min(max(((cx - sx) * ux + (cy - sy) * uy) / ln2, 0.0), 1.0)
        return math.hypot(cx - sx - t * ux, cy - sy - t * uy)

    near = sorted(doc["obstacles"], key=off_line)[:n]
    return {**doc, "name": f"{n} polygons", "obstacles": near}


def end_to_end_s(path: Path, out: Path) -> tuple[float, float]:
    """(wall seconds, CPU seconds) of one `python -m avoidd simulate` process."""
    cmd = [sys.executable, "-m", "avoidd", "simulate", str(path), "--out", str(out)]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    res = subprocess.run(cmd, capture_output=True, text=True, check=False)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if res.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} exited {res.returncode}: {res.stderr.strip()}")
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def phases_s(path: Path, out: Path) -> dict[str, float]:
    """CPU seconds of each phase in this process (median of three)."""
    runs: dict[str, list[float]] = {}
    clock = time.process_time
    for _ in range(3):
        t0 = clock()
        text = path.read_text(encoding="utf-8")
        with bulk_loading():  # as load_scenario reads it: the strict C loader, the collector paused
            doc = parse_yaml(text, str(path))
            t1 = clock()
            sc = parse_scenario(doc, str(path))
            t2 = clock()
        result = simulate(sc)
        t3 = clock()
        write_outputs(result, out, plot=False)
        t4 = clock()
        plot_result(result, out / "plot.png")
        t5 = clock()
        c_loader = getattr(yaml, "CSafeLoader", None)
        if c_loader is not None:
            with bulk_loading():
                yaml.load(text, Loader=c_loader)  # PyYAML's own C-parsed safe loader, without our checks
        t6 = clock()
        for name, v in (
            ("YAML (avoidd.files.reader.parse_yaml, as the CLI reads it)", t1 - t0),
            ("world: parse, build, check (parse_scenario)", t2 - t1),
            ("flight (simulate)", t3 - t2),
            ("trajectory.csv + summary.json", t4 - t3),
            ("plot.png", t5 - t4),
            ("for reference: yaml.CSafeLoader, collector paused", t6 - t5 if c_loader is not None else math.nan),
        ):
            runs.setdefault(name, []).append(v)
    return {k: statistics.median(v) for k, v in runs.items()}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=7, help="end-to-end runs of each world (default 7)")
    args = ap.parse_args()
    big = grid_doc()
    small = nearest_to_line(big, 10)
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        paths = {}
        for key, doc in (("10", small), ("10,000", big)):
            paths[key] = d / f"world_{len(doc['obstacles'])}.yaml"
            paths[key].write_text(yaml.safe_dump(doc, default_flow_style=None, sort_keys=False), encoding="utf-8")
        walls: dict[str, list[float]] = {k: [] for k in paths}
        cpus: dict[str, list[float]] = {k: [] for k in paths}
        for _ in range(args.runs):  # alternately, so that the machine's load falls on both alike
            for key, p in paths.items():
                wall, cpu = end_to_end_s(p, d / f"out_{key}")
                walls[key].append(wall)
                cpus[key].append(cpu)
        phases = {k: phases_s(p, d / f"phases_{k}") for k, p in paths.items()}
        times = {k: simulate(load_scenario(p)).time_s for k, p in paths.items()}
    print("## `avoidd simulate` end to end (seconds, a fresh process each run)")
    print(f"{args.runs} runs of each, alternating; the same vehicle, start and target")
    print("| obstacles | flight s | wall median | wall max | CPU median | wall ratio | CPU ratio |")
    print("|---:|---:|---:|---:|---:|---:|---:|")
    base_wall, base_cpu = statistics.median(walls["10"]), statistics.median(cpus["10"])
    for key in paths:
        wm, cm = statistics.median(walls[key]), statistics.median(cpus[key])
        print(
            f"| {key} | {times[key]:.1f} | {wm:.2f} | {max(walls[key]):.2f} | {cm:.2f} | {wm / base_wall:.2f} "
            f"| {cm / base_cpu:.2f} |"
        )
    ratio = statistics.median(walls["10,000"]) / base_wall
    print(f"goal: 10,000 obstacles within 2x of 10 (wall): {'met' if ratio <= 2.0 else 'NOT met'} ({ratio:.2f}x)")
    print("\n## Where the time goes (CPU seconds in one process, median of three)")
    print("| phase | " + " | ".join(f"{k} obstacles" for k in phases) + " |")
    print("|---|" + "---:|" * len(phases))
    for name in phases["10"]:
        print(f"| {name} | " + " | ".join(f"{phases[k][name]:.3f}" for k in phases) + " |")


if __name__ == "__main__":
    main()
