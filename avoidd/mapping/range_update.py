"""How the range knowledge changes by one observation: eq. 6.1 on returns (docs/range_sensing.md, section 3).

    E_i = E_(i-1) u F_i,        K_i = (K_(i-1) \\ F_i) u (S_i \\ E_i),

so that K_i = (S_1 u ... u S_i) minus (F_1 u ... u F_i): every shadow ever
cast, less everything ever seen free. What is observed free is removed; what
is in shadow stays until it is observed free (Obst_i = Obst_hat_i n
Obst_(i-1) with Obst_hat_i the complement of F_i). K gains cells only outside
E, which is what keeps a maneuver viable once it is (the theorem of section 5).

`shrink_by_cells` is the seam's second half for range sensors, beside
`shrink_by_fan` and `shrink_by_free` (`avoidd.mapping.update`): it takes the
observation as a value (`CellView`).
"""

from __future__ import annotations

from avoidd.errors import AvoiddError
from avoidd.mapping.cell_grid import CellMap
from avoidd.mapping.range_observation import CellView, cell_view
from avoidd.sensing.claims import ScanClaims


def shrink_by_cells(grid: CellMap, view: CellView) -> CellMap:
    """Eq. 6.1 for the observation `view`, made over this window (new arrays; `grid` is left as it was)."""
    if (view.i0, view.j0) != (grid.i0, grid.j0):
        raise AvoiddError("a CellView applies to the window it was made over; the window has moved since")
    seen = grid.seen_free.copy()
    known = grid.known.copy()
    seen.flat[view.free] = True
    known.flat[view.free] = False
    known.flat[view.shadow] = ~seen.flat[view.shadow]
    return grid.with_cells(seen, known)


def observe_claims(grid: CellMap, claims: ScanClaims) -> CellMap:
    """One knowledge update by a placed scan: its `cell_view`, then `shrink_by_cells`."""
    return shrink_by_cells(grid, cell_view(grid, claims))
