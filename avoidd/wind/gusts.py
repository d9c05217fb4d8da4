"""Dryden-like gusts that never leave their bounds: |g| <= G and |dg/dt| <= A (docs/wind.md, section 6).

Each axis of the *target* is the first-order Dryden filter sampled exactly, an
Ornstein-Uhlenbeck process with correlation time T = L / U and standard deviation G / 2:

    o[k+1] = a o[k] + sqrt(1 - a^2) (G / 2) xi[k],  a = exp(-dt / T),  xi ~ N(0, 1).

The gust follows the target by steps of at most A dt and is projected onto the disc |g| <= G.
The projection onto a convex set never lengthens a step, so both bounds hold by construction
(the gust is linear between samples, so dg/dt is the step over dt). Seeded: the same model
gives the same gusts, here and on any machine (numpy's PCG64).

>>> g = gust_samples(GustModel(2.0, 1.0, 20.0, seed=3), step_s=0.1, n=2000)
>>> bool((np.hypot(g[:, 0], g[:, 1]) <= 2.0 + 1e-12).all())
True
>>> bool((np.hypot(*np.diff(g, axis=0).T) <= 1.0 * 0.1 + 1e-12).all())
True
"""

from __future__ import annotations

import math
import random
from dataclasses import dataclass

import numpy as np

from avoidd.wind.model import Wind

DRYDEN_LENGTH_M = 300.0  # L: low-altitude Dryden length scale, about that of MIL-F-8785C at 50 m


@dataclass(frozen=True, slots=True)
class GustModel:
    """G, A, the airspeed U (the filter's time constant is L / U), L and the seed."""

    gust_m_s: float
    rate_m_s2: float
    airspeed_m_s: float
    length_m: float = DRYDEN_LENGTH_M
    seed: int = 0


def gust_samples(model: GustModel, step_s: float, n: int) -> np.ndarray:
    """g at t = 0, step, ..., n step as an (n + 1, 2) array of (east, north) m/s; g(0) = 0 (calm)."""
    out = np.zeros((n + 1, 2))
    big_g, rate = model.gust_m_s, model.rate_m_s2
    if big_g <= 0.0 or rate <= 0.0 or n <= 0:
        return out
    rng = np.random.default_rng(model.seed)
    a = math.exp(-step_s * model.airspeed_m_s / model.length_m)
    sigma = 0.5 * big_g
    noise = rng.standard_normal((n, 2)) * (sigma * math.sqrt(1.0 - a * a))
    ox, oy = (rng.standard_normal(2) * sigma).tolist()  # the target starts stationary
    gx = gy = 0.0
    most = rate * step_s
    for k, (nx, ny) in enumerate(noise.tolist()):
        ox, oy = a * ox + nx, a * oy + ny
        dx, dy = ox - gx, oy - gy
        d = math.hypot(dx, dy)
        if d > most:
            dx, dy = dx * most / d, dy * most / d
        gx, gy = gx + dx, gy + dy
        m = math.hypot(gx, gy)
        if m > big_g:
            gx, gy = gx * big_g / m, gy * big_g / m
        out[k + 1, 0] = gx
        out[k + 1, 1] = gy
    return out


def true_steady_wind(wind: Wind, seed: int) -> tuple[float, float]:
    """W_s, the simulators' true steady wind: the estimate off by the whole uncertainty delta (A1).

    The direction of the error is drawn from `seed`, so the headless plant and the emulator fly the same wind.
    """
    wx, wy = wind.steady_m_s
    delta = wind.uncertainty_m_s
    if delta <= 0.0:
        return wx, wy
    a = random.Random(f"wind-estimate-{seed}").uniform(0.0, 2.0 * math.pi)
    return wx + delta * math.cos(a), wy + delta * math.sin(a)
