"""Time-domain simulation of the polygonal-wear models and the parameter study (thesis ch. 5)."""
from .simulator import ContactLossError, Initiation, SimulationResult, read_profile_csv, simulate

__all__ = ["ContactLossError", "Initiation", "SimulationResult", "read_profile_csv", "simulate"]
