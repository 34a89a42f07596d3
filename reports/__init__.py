"""PDF stability reports (names imported on first use, PEP 562)."""
from importlib import import_module

__all__ = ["CrossCheck", "ReportData", "build_report", "compute_report", "cross_check"]


def __getattr__(name):
    if name in __all__:
        value = getattr(import_module(".pdf", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'reports' has no attribute {name!r}")
