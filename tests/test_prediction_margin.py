"""The supervisor's timing margin (docs/timing.md, section 3): decisions keep m_p to spare; degraded is judged
without it.

A fixed geometry: the thesis aircraft (U = 300 m/s, tau = 10 ms, T_d = 20 ms, r_c = 1000 m, eps = 27 m) flies
due south at the wall y <= 0, point-and-go to a target far behind it (the mission's command is 0). Both
maneuver centres are then r_c beside the vehicle, at the height y of its position: each maneuver's clearance
is y - (r_c + eps), the same on both sides, so both fail together and the supervisor goes straight to
avoid. Under the mission's command the next state's centres are U (T_d + tau) = 9 m south of the measured
position, and each tick takes them U tau = 3 m closer. The margin at this tick is
m_p = 2 U (4 ms + tau / 4) = 3.9 m (`avoidd.daemon.timing.prediction_margin_m`).
"""

from __future__ import annotations

import math

import pytest

from avoidd import KnownWorld, Mode, Supervisor, VehicleState
from avoidd.daemon.timing import prediction_margin_m
from avoidd.supervisor import Decision, SupervisorState
from tests.common import SOUTH_WALL, THESIS

SOUTH = -math.pi / 2.0
TARGET = (0.0, -100_000.0)  # far beyond the wall: point-and-go flies straight on (command 0)
MP = prediction_margin_m(THESIS.speed_m_s, THESIS.step_s)  # 3.9 m
RADIUS = THESIS.turn_radius_m + THESIS.tolerance_m  # r_c + eps = 1027 m
AHEAD = THESIS.speed_m_s * (THESIS.delay_s + THESIS.step_s)  # 9 m: the centres of x+ under the mission
PER_TICK = THESIS.speed_m_s * THESIS.step_s  # 3 m
K = 10  # the tick at which the mission leaves the maneuvers 2.0 m (less than m_p, more than 0)
Y0 = RADIUS + AHEAD + 2.0 + K * PER_TICK  # 1068 m north of the wall


def supervisor(margin_m: float) -> Supervisor:
    return Supervisor(KnownWorld((SOUTH_WALL,)), THESIS, TARGET, prediction_margin_m=margin_m)


def straight_south(margin_m: float, ticks: int) -> list[Decision]:
    """The vehicle measured flying straight south from Y0, one decision a tick, until the first avoid."""
    sup, memory, out = supervisor(margin_m), SupervisorState(), []
    for k in range(ticks):
        memory, d = sup.step(memory, VehicleState(0.0, Y0 - k * PER_TICK, SOUTH), k * THESIS.step_s)
        out.append(d)
        if d.mode.avoiding:
            break
    return out


def test_the_margin_is_the_daemons_for_this_vehicle() -> None:
    assert pytest.approx(3.9) == MP
    assert 0.0 < 2.0 < MP < 2.0 + PER_TICK  # tick K fails only with the margin, tick K - 1 (5.0 m) with neither


def test_a_maneuver_viable_only_without_the_margin_starts_the_avoidance_one_tick_earlier() -> None:
    with_margin, without = straight_south(MP, 3 * K), straight_south(0.0, 3 * K)
    assert len(with_margin) == K + 1 and len(without) == K + 2  # the first avoid at tick K, and at K + 1
    # Tick K - 1: 5.0 m left under the mission, more than m_p: both go on with the mission, and both report
    # the clearance at eps itself (the margin is not subtracted from what is reported).
    for d in (with_margin[K - 1], without[K - 1]):
        assert not d.mode.avoiding and d.omega_cmd_rad_s == 0.0
        assert d.clearance_m == pytest.approx(5.0, abs=1e-6)
    # Tick K: 2.0 m left, viable at eps (the supervisor without the margin flies on with the mission) but not
    # with m_p = 3.9 m to spare: the supervisor with it starts the maneuver here.
    assert not without[K].mode.avoiding and without[K].omega_cmd_rad_s == 0.0
    assert without[K].clearance_m == pytest.approx(2.0, abs=1e-6)
    assert with_margin[K].mode is Mode.AVOID_LEFT and with_margin[K].omega_cmd_rad_s > 0.0
    assert not with_margin[K].degraded  # the full turn from x_e keeps 5.0 m at eps (2.0 + U tau)
    # Tick K + 1: -1.0 m, and the supervisor without the margin starts it one tick later.
    assert without[K + 1].mode is Mode.AVOID_LEFT
    assert all(not d.degraded for d in with_margin + without)


def first_avoid(margin_m: float, full_turn_clearance_m: float) -> tuple[SupervisorState, Decision]:
    """One tick from a fresh memory where the full turn from x_e leaves `full_turn_clearance_m` at eps (the mission
    U tau = 3 m less: both maneuvers fail under it)."""
    y = RADIUS + THESIS.speed_m_s * THESIS.delay_s + full_turn_clearance_m
    return supervisor(margin_m).step(SupervisorState(), VehicleState(0.0, y, SOUTH), 0.0)


@pytest.mark.parametrize(("clearance_m", "degraded"), [(1.0, False), (3.8, False), (-1.0, True)])  # 3.8: under m_p
def test_degraded_is_judged_at_eps_itself_when_a_maneuver_starts(clearance_m: float, degraded: bool) -> None:
    """A maneuver that keeps 0 < c < m_p at eps cannot keep the margin, yet its tick is not degraded: the
    invariant (a viable maneuver at r_c + eps) is proven; only c <= 0 is degraded. The clearance reported is at
    eps, and the command is the full turn (no rate closer to the mission keeps m_p to spare)."""
    _, d = first_avoid(MP, clearance_m)
    assert d.mode is Mode.AVOID_LEFT and d.degraded is degraded
    assert d.omega_cmd_rad_s == pytest.approx(THESIS.max_turn_rate_rad_s)
    assert d.clearance_m == pytest.approx(clearance_m, abs=1e-6)
    assert first_avoid(0.0, clearance_m)[1].degraded is degraded  # without the margin: the same verdict


@pytest.mark.parametrize(("clearance_m", "degraded"), [(1.0, False), (-1.0, True)])
def test_degraded_is_judged_at_eps_itself_while_skirting(clearance_m: float, degraded: bool) -> None:
    """The next tick, in avoid_left with the full turn in flight (the vehicle measured where it flew straight,
    the command acting from T_d): the skirt finds no rate with m_p to spare, and the tick is degraded only if
    the maneuver itself is not viable at r_c + eps."""
    memory, d0 = first_avoid(MP, clearance_m)
    measured = VehicleState(0.0, RADIUS + THESIS.speed_m_s * THESIS.delay_s + clearance_m - PER_TICK, SOUTH)
    memory, d = supervisor(MP).step(memory, measured, THESIS.step_s)
    assert d.mode is Mode.AVOID_LEFT and d.degraded is degraded
    assert d.omega_cmd_rad_s == pytest.approx(THESIS.max_turn_rate_rad_s)
    assert d.clearance_m == pytest.approx(clearance_m, abs=1e-6)  # the same circle as the tick before, at eps
    assert memory.degraded_ticks == (2 if degraded else 0) and d0.degraded is degraded
