"""The performance report: the paper's figures and tables from chain output folders.

``acts-hough report RUN_DIR... -o REPORT_DIR [--compare LABEL=RUN_DIR ...]``
"""

from acts_hough.report.build import Report, build_report
from acts_hough.report.inputs import Inputs, select_inputs
from acts_hough.report.runs import Run, RunError
from acts_hough.timing import timing_by_branch

__all__ = ["Inputs", "Report", "Run", "RunError", "build_report", "select_inputs", "timing_by_branch"]
