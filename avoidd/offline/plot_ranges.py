"""The range knowledge on a flight's plot: what the scans saw free, and what is known (docs/range_sensing.md).

Kept apart from `avoidd.offline.plot` (which calls `draw_range_knowledge` once, after the obstacles): the cells
seen free are shaded pale green, the known cells cyan, and the free space of some of the flight's scans (at
most OUTLINED_SCANS, evenly spread) is outlined in thin green. The cells are those of the window the flight
ends in: what lies farther than keep_m from the end was forgotten, and is drawn so (unshaded).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from avoidd.mapping.range_mapping import RangeMapping

SEEN_FREE_RGBA = (0.55, 0.85, 0.55, 0.30)
KNOWN_RGBA = (0.0, 0.75, 0.85, 0.65)
OUTLINED_SCANS = 12  # the free space of this many scans, evenly spread over the flight


def range_mapping_of(knowledge: object) -> RangeMapping | None:
    """The RangeMapping behind a flight's knowledge (the headless lidar's), or None for any other model."""
    if isinstance(knowledge, RangeMapping):
        return knowledge
    m = getattr(knowledge, "mapping", None)
    return m if isinstance(m, RangeMapping) else None


def draw_range_knowledge(ax: Any, knowledge: object) -> bool:
    """Draw the range knowledge of `knowledge` on `ax`, if it has one; True when it did."""
    m = range_mapping_of(knowledge)
    if m is None or m.grid is None:
        return False
    g = m.grid
    img = np.zeros((*g.known.shape, 4))
    img[g.seen_free] = SEEN_FREE_RGBA
    img[g.known] = KNOWN_RGBA
    x0, y0, x1, y1 = g.bounds
    ax.imshow(img, origin="lower", extent=(x0, x1, y0, y1), interpolation="nearest", zorder=0.5)
    labelled = False
    step = max(1, len(m.recent) // OUTLINED_SCANS)
    for outline in m.recent[::step]:
        free = outline.free_region()
        for part in getattr(free, "geoms", [free]):
            ext = getattr(part, "exterior", None)
            if ext is None:
                continue
            xs, ys = ext.xy
            ax.plot(
                list(xs),
                list(ys),
                color="green",
                linewidth=0.4,
                alpha=0.5,
                zorder=0.6,
                label=None if labelled else "a scan's free space",
            )
            labelled = True
    ax.plot([], [], color=KNOWN_RGBA[:3], linewidth=6, label="known (range knowledge)")
    ax.plot([], [], color=SEEN_FREE_RGBA[:3], linewidth=6, label="seen free")
    return True
