"""`avoidd replay`: the timeline printed, summary.json, decisions.csv and plot.png written."""

from __future__ import annotations

from pathlib import Path

from avoidd.errors import InputError
from avoidd.files.reader import MAX_TEXT_BYTES, MAX_TLOG_BYTES, prepare_output_dir, read_bytes
from avoidd.files.tlog_params import param_values
from avoidd.offline.replay.flight import replay
from avoidd.offline.replay.limits import PARAM_NAMES, autopilot_params, describe
from avoidd.offline.replay.result import ReplayResult
from avoidd.offline.replay.world import load_world, parse_origin
from avoidd.supervisor.modes import Mode

# decisions.csv (docs/outputs.md): the unit and the sign in each name; the yaw rate is MAVLink's, clockwise positive.
DECISIONS_HEADER = ("t_s", "x_east_m", "y_north_m", "yaw_rate_cmd_cw_rad_s", "supervisor_mode", "clearance_m")


def timeline(res: ReplayResult) -> list[str]:
    """The mode transitions and, per intervention, the yaw-rate commands it would have sent (MAVLink's sign)."""
    t0 = res.stats.first_t_s or 0.0
    lines = ["mode transitions; yaw-rate commands in MAVLink's sign, clockwise positive (as in decisions.csv)"]
    cmds = res.commands
    k = 0
    for tr in res.transitions:
        lines.append(
            f"{tr['t_s'] - t0:9.2f} s  {tr['from']:>11} -> {tr['to']:<11} ({tr['event']}) at "
            f"({tr['x_m']:.1f}, {tr['y_m']:.1f}) m, yaw-rate command {tr['yaw_rate_cmd_cw_rad_s'] + 0.0:+.3f} rad/s"
        )
        if Mode(tr["to"]).avoiding:
            run = []
            while k < len(cmds) and cmds[k][0] < tr["t_s"]:
                k += 1
            while k < len(cmds) and cmds[k][4] == tr["to"]:
                run.append(cmds[k][3])
                k += 1
                if k < len(cmds) and cmds[k][0] - cmds[k - 1][0] > 1.5 * res.world.limits.step_s:
                    break
            if run:
                lines.append(
                    f"{'':13}{len(run)} yaw-rate commands over {len(run) * res.world.limits.step_s:.1f} s, "
                    f"from {min(run):+.3f} to {max(run):+.3f} rad/s"
                )
    return lines


def write_outputs(res: ReplayResult, out: Path, plot: bool = True) -> None:
    """summary.json, decisions.csv (every intervention tick), known_obstacles.geojson (with range scans), plot.png."""
    import csv
    import json

    prepare_output_dir(out)
    (out / "summary.json").write_text(json.dumps(res.summary(), indent=2) + "\n", encoding="utf-8")
    t0 = res.stats.first_t_s or 0.0
    with (out / "decisions.csv").open("w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow(DECISIONS_HEADER)
        for t, x, y, r, m, c in res.commands:
            w.writerow((f"{t - t0:.3f}", f"{x:.3f}", f"{y:.3f}", f"{r:.5f}", m, f"{c:.3f}"))
    known = res.ranges.geojson() if res.ranges is not None else None
    if known is not None:  # the scans' knowledge, as `avoidd simulate` and `avoidd --sim` write it
        (out / "known_obstacles.geojson").write_text(json.dumps(known) + "\n", encoding="utf-8")
    if plot and res.track:
        plot_replay(res, out / "plot.png")


def plot_replay(res: ReplayResult, path: Path) -> None:
    """The flight in blue, the ticks where the supervisor would have intervened in red, the obstacles grey; with range
    scans the cells seen free and the known cells (avoidd.offline.plot_ranges)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from avoidd.offline.plot import _draw_obstacle

    xs = [p[1] for p in res.track]
    ys = [p[2] for p in res.track]
    span = max(max(xs) - min(xs), max(ys) - min(ys), 10.0)
    pad = 0.15 * span + 2.0 * res.world.limits.turn_radius_m
    view = (min(xs) - pad, min(ys) - pad, max(xs) + pad, max(ys) + pad)
    fig, ax = plt.subplots(figsize=(7.0, 7.0), dpi=110)
    for o in res.obstacles:
        _draw_obstacle(ax, o, view)
    if res.ranges is not None and res.ranges.feed is not None:  # the scans' free space and knowledge
        from avoidd.offline.plot_ranges import draw_range_knowledge

        draw_range_knowledge(ax, res.ranges.feed)
    ax.plot(xs, ys, color="blue", linewidth=1.0, zorder=3, label="recorded flight")
    avoid = [(p[1], p[2]) for p in res.track if Mode(p[3]).avoiding]
    if avoid:
        ax.plot(*zip(*avoid, strict=True), "o", color="red", markersize=2.5, zorder=4, label="would intervene")
    ax.plot([xs[0]], [ys[0]], marker="*", markersize=14, color="black", zorder=5, label="first fix")
    ax.set_xlim(view[0], view[2])
    ax.set_ylim(view[1], view[3])
    ax.set_aspect("equal")
    ax.set_xlabel("x east [m]")
    ax.set_ylabel("y north [m]")
    ax.set_title(f"replay: {res.interventions} interventions over {res.ticks} ticks")
    ax.grid(True, linewidth=0.3)
    ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def run(
    tlog: str,
    world_path: str,
    *,
    origin: str | None = None,
    sysid: int | None = None,
    out: str = "out/replay",
    limits: dict[str, float] | None = None,
    quiet: bool = False,
    plot: bool = True,
    disarmed: bool = False,
    max_text_bytes: int = MAX_TEXT_BYTES,
    max_tlog_bytes: int = MAX_TLOG_BYTES,
) -> int:
    """`avoidd replay`: print the timeline, write the outputs; 0 replayed, 1 nothing to replay (no usable position)."""
    import sys

    geo_origin = parse_origin(origin) if origin else None
    world = load_world(world_path, limits, max_text_bytes)
    data = read_bytes(tlog, InputError, max_tlog_bytes)  # a regular file under the limit (avoidd.files.reader)
    prepare_output_dir(out)  # before the replay: an --out that is a file is said at once
    if not data:
        raise InputError(tlog, "is empty")
    # A world file has no vehicle: the limits not given are the log's parameters, else assumed, and said.
    world = world.with_log_params(autopilot_params(param_values(data, PARAM_NAMES), sysid))
    whose = "the scenario's" if world.geo is None else "for a world file"
    print(f"vehicle limits ({whose}): {describe(world.limits, world.limit_sources)}")
    from tqdm import tqdm

    bar = tqdm(total=len(data), unit="B", unit_scale=True, desc="replay", disable=quiet or not sys.stderr.isatty())
    try:
        res = replay(data, world, sysid=sysid, origin=geo_origin, disarmed=disarmed, progress=bar.update)
    finally:
        bar.close()
    if res.stats.messages == 0:
        raise InputError(tlog, "holds no MAVLink message (is it a tlog?)")
    for line in timeline(res):
        print(line)
    write_outputs(res, Path(out), plot=plot)
    st = res.stats
    skipped = (
        f"{st.bad_frames} corrupt frames, {st.backward_timestamps} backward timestamps, "
        f"{st.skipped_bytes} bytes skipped, {st.truncated_bytes} bytes cut short at the end, "
        f"{st.absurd_timestamps} absurd timestamps, {sum(res.skipped_samples.values())} absurd samples skipped"
    )
    print(f"{tlog}: {st.messages} messages ({skipped}); systems {', '.join(res.systems) or 'none'}")
    if res.autopilot is None:
        which = f"system {sysid}" if sysid is not None else "any system"
        print(f"{tlog}: no autopilot HEARTBEAT from {which}: nothing to replay -> {out}")
        return 1
    if res.positions_used and not res.ticks and not disarmed:
        print(f"{tlog}: the vehicle never flew armed with a position fix: nothing replayed (try --disarmed) -> {out}")
        return 1
    if not res.usable:
        print(
            f"{tlog}: no usable position from autopilot {res.autopilot[0]},{res.autopilot[1]} "
            f"({res.positions_without_fix} GLOBAL_POSITION_INT without a fix, "
            f"{st.per_type.get('LOCAL_POSITION_NED', 0)} LOCAL_POSITION_NED): nothing replayed -> {out}"
        )
        return 1
    print(
        f"{tlog}: {res.ticks} ticks on {res.positions_used} positions ({res.position_source}, origin from "
        f"{res.origin_source or 'the scenario frame'}), {len(res.transitions)} transitions, "
        f"{res.interventions} interventions -> {out}"
    )
    rs = res.ranges.summary() if res.ranges is not None else None
    if rs is not None:
        print(f"{tlog}: range scans: {rs} -> known_obstacles.geojson")
    w = res.wind
    if w is not None and w.active:  # which wind it flew with (summary.json has each one)
        print(f"{tlog}: in wind: {w.messages} {w.message_kind} messages, {w.changes} winds flown, "
              f"the largest estimate {w.max_estimate_m_s:.1f} m/s")  # fmt: skip
    return 0
