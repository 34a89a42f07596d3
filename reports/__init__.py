"""PDF stability reports."""
from .pdf import CrossCheck, ReportData, build_report, compute_report, cross_check

__all__ = ["CrossCheck", "ReportData", "build_report", "compute_report", "cross_check"]
