from .p2020 import ConfigResult, P2020Config, StudyResult, memory_estimate, run_p2020_study
from .report import RESULT_COLUMNS, planned_files, write_p2020_report
from .summary import summary_markdown

__all__ = [
    "RESULT_COLUMNS",
    "ConfigResult",
    "P2020Config",
    "StudyResult",
    "memory_estimate",
    "planned_files",
    "run_p2020_study",
    "summary_markdown",
    "write_p2020_report",
]
