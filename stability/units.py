"""Unit conversions and constants used throughout the package (one definition each)."""
from __future__ import annotations

import math

__all__ = ["KMH", "TWO_PI"]

#: (km/h) -> (m/s): V [m/s] = KMH * speed [km/h].
KMH = 1.0 / 3.6
#: 2*pi: one revolution [rad], the wear loop's delay in the rotation angle (eq. 3.21).
TWO_PI = 2.0 * math.pi
