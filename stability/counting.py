"""Zero counts of the wear loop by the argument principle and by strips (re-exports).

The stages live one idea per module in :mod:`stability.wearloop`: :mod:`~.wearloop.contour`
(argument-principle counts on rectangles, on the certificate layer's counter),
:mod:`~.wearloop.axis` (where the right-half-plane contour runs) and
:mod:`~.wearloop.strips` (Rouche strip by strip).
"""
from __future__ import annotations

from .wearloop.axis import (AXIS_CLEARANCE, AXIS_OFFSETS, INDENT_FRACTION, INDENT_MIN, AxisSetup,
                            axis_setup)
from .wearloop.contour import (CountResult, contour_features, count_positive_real_roots,
                               count_zeros, region_count, rhp_count)
from .wearloop.strips import StripCount, strip_counts

__all__ = ["AXIS_CLEARANCE", "AXIS_OFFSETS", "AxisSetup", "CountResult", "INDENT_FRACTION",
           "INDENT_MIN", "StripCount", "axis_setup", "contour_features", "count_positive_real_roots",
           "count_zeros", "region_count", "rhp_count", "strip_counts"]
