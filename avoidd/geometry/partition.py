"""Convex partition of a simple polygon (section 5.1.3, remark 1).

The thesis removes ears (section 5.1.3.1, "subtracting ears") until what is
left is convex. Ear removal alone gives many thin triangles, so after it we
merge pieces across their shared diagonals wherever the union stays convex
(Hertel and Mehlhorn's rule), which leaves at most four times the minimal
number of pieces and usually far fewer triangles than plain ear removal.

Vertices are (x, y) tuples of a counter-clockwise ring without repeats.

>>> square_with_notch = [(0, 0), (4, 0), (4, 4), (2, 2), (0, 4)]
>>> pieces = convex_partition(square_with_notch)
>>> len(pieces), all(is_convex(p) for p in pieces)
(2, True)
"""

from __future__ import annotations

from collections.abc import Sequence

Point = tuple[float, float]


def cross(o: Point, a: Point, b: Point) -> float:
    """z of (a - o) x (b - o): > 0 when o, a, b turn counter-clockwise."""
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def is_convex(ring: Sequence[Point], tol: float = 0.0) -> bool:
    """True when every corner of the counter-clockwise ring turns left (or is straight)."""
    n = len(ring)
    scale = max(1.0, max(abs(c) for p in ring for c in p))
    eps = tol if tol > 0.0 else 1e-12 * scale * scale
    return all(cross(ring[i - 1], ring[i], ring[(i + 1) % n]) >= -eps for i in range(n))


def _in_triangle(p: Point, a: Point, b: Point, c: Point) -> bool:
    return cross(a, b, p) >= 0.0 and cross(b, c, p) >= 0.0 and cross(c, a, p) >= 0.0


def ear_removal(ring: Sequence[Point]) -> list[list[int]]:
    """Pieces (as vertex indices) from removing ears until the rest is convex (section 5.1.3.1).

    An ear at V is the triangle (previous, V, next) whose closing side is a
    diagonal (definition 33): V is convex and no other vertex lies in it.
    """
    idx = list(range(len(ring)))
    pieces: list[list[int]] = []
    guard = 0
    while len(idx) > 3 and not is_convex([ring[i] for i in idx]):
        n = len(idx)
        for k in range(n):
            a, b, c = idx[k - 1], idx[k], idx[(k + 1) % n]
            if cross(ring[a], ring[b], ring[c]) <= 0.0:
                continue  # reflex or straight corner: not an ear
            if any(
                _in_triangle(ring[j], ring[a], ring[b], ring[c])
                for j in idx
                if j not in (a, b, c) and ring[j] not in (ring[a], ring[b], ring[c])
            ):
                continue
            pieces.append([a, b, c])
            del idx[k]
            break
        else:  # pragma: no cover - a simple polygon always has an ear (two-ears theorem)
            raise ValueError("no ear found: the polygon is not simple")
        guard += 1
        if guard > 10 * len(ring):  # pragma: no cover
            raise ValueError("ear removal did not terminate")
    pieces.append(idx)
    return pieces


def convex_partition(ring: Sequence[Point]) -> list[list[Point]]:
    """Convex pieces covering the polygon exactly: ear removal, then Hertel-Mehlhorn merging."""
    pts = [(float(x), float(y)) for x, y in ring]
    pieces = ear_removal(pts)
    merged = True
    while merged:
        merged = False
        for i in range(len(pieces)):
            pi = pieces[i]
            edges_i = {(pi[k], pi[(k + 1) % len(pi)]) for k in range(len(pi))}
            for j in range(i + 1, len(pieces)):
                pj = pieces[j]
                shared = next(
                    (
                        (pj[k], pj[(k + 1) % len(pj)])
                        for k in range(len(pj))
                        if (pj[(k + 1) % len(pj)], pj[k]) in edges_i
                    ),
                    None,
                )
                if shared is None:
                    continue
                union = _union_ring(pi, pj, shared)
                if union is not None and is_convex([pts[v] for v in union]):
                    pieces[i] = union
                    del pieces[j]
                    merged = True
                    break
            if merged:
                break
    return [[pts[v] for v in piece] for piece in pieces]


def _union_ring(p: list[int], q: list[int], shared: tuple[int, int]) -> list[int] | None:
    """Join two counter-clockwise rings along the edge q has as (u, v) and p has as (v, u)."""
    u, v = shared
    # In q the edge runs u -> v; walk q from v round to u (the part without the edge).
    k = q.index(v)
    q_path = q[k:] + q[:k]  # v ... u
    # In p the edge runs v -> u; walk p from u round to v.
    m = p.index(u)
    p_path = p[m:] + p[:m]  # u ... v
    if q_path[-1] != u or p_path[-1] != v:
        return None
    ring = q_path[:-1] + p_path[:-1]  # v ... (before u), u ... (before v)
    return ring if len(set(ring)) == len(ring) else None
