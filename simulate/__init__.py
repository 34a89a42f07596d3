"""Time-domain simulation of the polygonal-wear models and the parameter study (thesis ch. 5).

The names are imported on first use (PEP 562), so the commands start light.
"""
from importlib import import_module

__all__ = ["ContactLossError", "Initiation", "SimulationResult", "read_profile_csv", "simulate"]


def __getattr__(name):
    if name in __all__:
        value = getattr(import_module(".simulator", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'simulate' has no attribute {name!r}")
