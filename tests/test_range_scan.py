"""Range scans as values: bad input is rejected by the constructor with one line naming the field, and nothing is
asserted from it; the readings' kinds; the source semantics' safe default (docs/range_sensing.md, section 1)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from avoidd.errors import InputError
from avoidd.sensing import (
    DENSE_LIDAR,
    Beam,
    Pose,
    RangeScan,
    ScanError,
    ScanFrame,
    SourceModel,
    claims_of,
    uniform_scan,
)
from avoidd.sensing.scan import OVERLAP_TOLERANCE_RAD

INC = 2.0 * math.pi / 72


def lidar(distances: list[float | None] | None = None, **kw: object) -> RangeScan:
    d = [10.0] * 72 if distances is None else distances
    args: dict[str, object] = dict(
        source="lidar",
        time_s=1.0,
        frame=ScanFrame.BODY,
        angles_rad=tuple(INC * j for j in range(len(d))),
        widths_rad=(INC,) * len(d),
        distances_m=tuple(d),
        min_range_m=0.2,
        max_range_m=40.0,
    )
    args.update(kw)
    return RangeScan(**args)  # type: ignore[arg-type]


BAD = [
    ("NaN distance", dict(distances_m=(math.nan,) + (1.0,) * 71), r"distances_m\[0\]: must be None, inf or a distance"),
    ("negative distance", dict(distances_m=(1.0,) * 71 + (-1.0,)), r"distances_m\[71\]: must be None"),
    ("string distance", dict(distances_m=("far",) + (1.0,) * 71), r"distances_m\[0\]"),
    ("NaN angle", dict(angles_rad=(math.nan,) + tuple(INC * j for j in range(1, 72))), r"angles_rad\[0\]: must be"),
    ("wrong lengths", dict(angles_rad=(0.0,) * 71), "71 angles and 72 widths for 72 distances"),
    ("no sectors", dict(angles_rad=(), widths_rad=(), distances_m=()), "must hold 1 to 3600 sectors"),
    ("unknown frame", dict(frame="up"), "frame: must be one of body, world, got 'up'"),
    ("frame as a number", dict(frame=12), "frame: must be one of body, world, got 12"),
    ("zero width", dict(widths_rad=(0.0,) * 72), r"widths_rad\[0\]: must be in .* \(absurd increment\)"),
    ("width above pi", dict(widths_rad=(4.0,) * 72), r"widths_rad\[0\].*absurd increment"),
    ("overlapping sectors", dict(widths_rad=(2 * INC,) * 72), "sectors overlap or span more than a turn"),
    ("NaN time", dict(time_s=math.nan), "time_s: must be a finite number"),
    ("max below min", dict(min_range_m=5.0, max_range_m=1.0), "max_range_m: must be finite and above min_range_m"),
    ("negative min", dict(min_range_m=-1.0), "min_range_m: must be a finite number >= 0"),
    ("infinite max", dict(max_range_m=math.inf), "max_range_m"),
    ("no source name", dict(source=""), "source: must be a non-empty name"),
]


@pytest.mark.parametrize(("kw", "message"), [b[1:] for b in BAD], ids=[b[0] for b in BAD])
def test_a_bad_scan_is_rejected_with_one_line_naming_the_field(kw: dict, message: str) -> None:
    with pytest.raises(ScanError, match=message) as e:
        lidar(**kw)
    assert "\n" not in str(e.value)
    assert isinstance(e.value, InputError)


@pytest.mark.parametrize("increment", [0.0, math.nan, 1e-9, math.inf, 2 * INC])
def test_an_absurd_increment_is_rejected(increment: float) -> None:
    with pytest.raises(ScanError, match="increment|absurd"):
        uniform_scan("lidar", 0.0, ScanFrame.BODY, 0.0, increment, [1.0] * 72, 0.2, 40.0)


def test_a_clockwise_increment_is_the_same_layout() -> None:
    cw = uniform_scan("lidar", 0.0, ScanFrame.BODY, 0.0, -INC, [1.0] * 72, 0.2, 40.0)
    assert cw.widths_rad == (INC,) * 72
    assert cw.angles_rad[1] == pytest.approx(-INC)


@settings(max_examples=60, deadline=None)
@given(
    st.lists(
        st.one_of(st.none(), st.floats(allow_nan=True, allow_infinity=True), st.integers(-5, 5), st.text(max_size=2)),
        min_size=0,
        max_size=80,
    ),
    st.floats(allow_nan=True, allow_infinity=True),
)
def test_any_scan_is_a_value_or_a_scan_error_never_a_crash(distances: list, angle0: float) -> None:
    n = len(distances)
    try:
        s = RangeScan("fuzz", 0.0, ScanFrame.WORLD, tuple(angle0 + INC * j for j in range(n)), (INC,) * n,
                      tuple(distances), 0.0, 40.0)  # fmt: skip
    except ScanError:
        return
    # Accepted: every distance is None, inf or a finite distance >= 0, and every reading has a kind.
    assert all(d is None or d == math.inf or (math.isfinite(d) and d >= 0.0) for d in s.distances_m)
    assert len(s.readings()) == n


def test_reading_kinds() -> None:
    s = lidar([None, math.inf, 0.1, 50.0, 12.0] + [1.0] * 67)
    assert s.readings()[:5] == ("none", "clear", "none", "none", "return")


def test_the_default_source_asserts_no_free_space() -> None:
    """Safe default: a single ray, no free area; only obstacles (the shadow along the ray)."""
    c = claims_of(lidar([math.inf] * 36 + [5.0] * 36), SourceModel(), Pose(0.0, 0.0, 0.0, 0.0), 10.0, 1.0)
    assert not c.any_free and c.any_shadow
    assert c.free_region().is_empty
    dense = claims_of(lidar([math.inf] * 36 + [5.0] * 36), DENSE_LIDAR, Pose(0.0, 0.0, 0.0, 0.0), 10.0, 1.0)
    assert dense.any_free and dense.free_region().area > 0.0


def test_a_scan_of_no_information_asserts_nothing() -> None:
    for source in (DENSE_LIDAR, SourceModel(beam=Beam.RAY, beam_half_width_rad=0.02), SourceModel(beam=Beam.POINTS)):
        c = claims_of(lidar([None] * 72), source, Pose(0.0, 0.0, 0.0, 0.0), 10.0, 1.0)
        assert not c.any_free and not c.any_shadow


@pytest.mark.parametrize(
    ("kw", "message"),
    [
        (dict(beam="cone"), "beam: must be one of sector, ray, points"),
        (dict(range_error_m=-0.1), "range_error_m: must be a finite number >= 0"),
        (dict(angle_error_rad=1.0), "angle_error_rad: must be below pi / 4"),
        (dict(offset_m=(0.0,)), "offset_m: must be two finite numbers"),
        (dict(yaw_offset_rad=math.nan), "yaw_offset_rad: must be a finite number"),
    ],
)
def test_bad_source_settings_are_refused(kw: dict, message: str) -> None:
    with pytest.raises(InputError, match=message):
        SourceModel(**kw)


def test_least_over_spans_matches_a_brute_force_minimum() -> None:
    rng = np.random.default_rng(3)
    d = [
        None if rng.random() < 0.2 else (math.inf if rng.random() < 0.2 else float(rng.uniform(1, 30)))
        for _ in range(72)
    ]
    for src in (DENSE_LIDAR, SourceModel(beam=Beam.RAY, beam_half_width_rad=0.01, angle_error_rad=0.03)):
        c = claims_of(lidar(d), src, Pose(0.0, 0.0, 0.0, 0.7), 10.0, 1.0)
        centres = rng.uniform(-7, 7, 300)
        halves = rng.uniform(0.0, 0.6, 300)
        f, s = c.least_over(centres, halves)
        # brute force: sample the interval tables on a fine grid of directions within each widened span
        ends = np.r_[c.starts_rad[1:], c.base_rad + 2 * math.pi]
        for k in range(300):
            h = halves[k] + c.angle_error_rad
            th = np.mod(np.linspace(centres[k] - h, centres[k] + h, 4001) - c.base_rad, 2 * math.pi) + c.base_rad
            idx = np.searchsorted(c.starts_rad, th, side="right") - 1
            widths = ends - c.starts_rad
            fv = np.where(widths[idx] > OVERLAP_TOLERANCE_RAD, c.free_m[idx], np.inf)  # narrower: rounding
            assert f[k] <= fv.min() + 1e-12  # never more free than any direction of the span says
            sv = c.shadow_m[idx]
            assert s[k] <= sv.min() + 1e-12  # the shadow starts no later than any direction of the span says
