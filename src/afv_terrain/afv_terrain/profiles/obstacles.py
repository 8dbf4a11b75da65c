"""Discrete obstacles on flat ground: the half-round of NRMM's shock (2.5 g) criterion.

A half-round of height h is a half cylinder of radius h lying across the track:
z(x) = sqrt(h^2 - (x - x_c)^2) for |x - x_c| <= h, else 0, centred at x_c = start + h.
(``bump`` is a (1 - cos) wave, smooth at its ends: not this shape.)

Its slope -(x - x_c) / z is unbounded at both edges (the ground turns vertical there), so
a road *velocity* sampled point by point cannot represent it: drive a model with the
displacement only (:func:`afv_mobility.ride_limits.obstacle.obstacle_record` removes the
velocity input by a change of state). ``slope`` gives the exact slope inside the open
interval and 0 on flat ground and at the two edge points themselves.
"""
from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from .base import RoadProfile, check_finite, check_positive, distances


class HalfRound(RoadProfile):
    """A half-round obstacle of ``height`` h (m) whose leading edge is at ``start`` (m)."""

    def __init__(self, height: float, start: float = 0.0) -> None:
        self.name = 'half-round'
        self.height = check_positive(height, 'height', self.name)
        self.start = check_finite(start, 'start', self.name)
        self.centre = self.start + self.height
        self.length = self.start + 2.0 * self.height

    def elevation(self, x: ArrayLike) -> np.ndarray:
        u = distances(x) - self.centre
        return np.sqrt(np.clip(self.height * self.height - u * u, 0.0, None))

    def slope(self, x: ArrayLike) -> np.ndarray:
        u = distances(x) - self.centre
        inside = np.abs(u) < self.height
        z = np.sqrt(np.where(inside, self.height * self.height - u * u, 1.0))
        return np.where(inside, -u / z, 0.0)

    def describe(self) -> dict[str, str]:
        return {'profile': self.name, 'height_m': f'{self.height:g}',
                'radius_m': f'{self.height:g}', 'start_m': f'{self.start:g}',
                'length_m': f'{self.length:g}'}
