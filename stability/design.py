"""Design studies: sensitivities, two-parameter stability charts, large parameter sweeps.

One place to import the design-study tools from; each idea lives in its module:

* :mod:`stability.sensitivity` - :func:`root_sensitivity`, :func:`band_sensitivities`
  (implicit-function theorem);
* :mod:`stability.chart` - :func:`stability_chart` (boundaries Re s_k(p, V) = 0 by
  continuation);
* :mod:`stability.population` - :func:`design_sweep` (many parameter sets, parallel,
  resumable).
"""
from .chart import BoundaryCurve, StabilityChart, stability_chart
from .population import BAND_DTYPE, DesignSweep, design_sweep, evaluate_chunk
from .sensitivity import BandSensitivity, band_sensitivities, root_sensitivities, root_sensitivity

__all__ = ["BoundaryCurve", "StabilityChart", "stability_chart", "BAND_DTYPE", "DesignSweep",
           "design_sweep", "evaluate_chunk", "BandSensitivity", "band_sensitivities",
           "root_sensitivities", "root_sensitivity"]
