"""Wind: the unicycle in a moving air mass, the ground circle that stays invariant in it, and the supervisor's
limits and margins there (docs/wind.md). Pure: no I/O, no clock."""

from avoidd.wind.gusts import GustModel, gust_samples, true_steady_wind
from avoidd.wind.margins import TrackMargins, WindLimits, default_tolerance_m, derive
from avoidd.wind.model import DEFAULT_GUST_RISE_S, Wind, air_velocity_from_meteorological
from avoidd.wind.triangle import (
    course_of,
    ground_arc,
    ground_speed_on_course,
    heading_for_course,
    heading_rate_for_curvature,
    predict_in_air_mass,
    turn_radius_in_wind_m,
)

__all__ = [
    "DEFAULT_GUST_RISE_S",
    "GustModel",
    "TrackMargins",
    "Wind",
    "WindLimits",
    "air_velocity_from_meteorological",
    "course_of",
    "default_tolerance_m",
    "derive",
    "ground_arc",
    "ground_speed_on_course",
    "gust_samples",
    "heading_for_course",
    "heading_rate_for_curvature",
    "predict_in_air_mass",
    "true_steady_wind",
    "turn_radius_in_wind_m",
]
