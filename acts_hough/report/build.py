"""Build the report: the paper's Performance section, reproduced from chain outputs.

The sections (acts_hough.report.sections) write into one ``Report``: its document, its
figures and tables, the rows of the side-by-side table and what was skipped.
"""

from __future__ import annotations

from pathlib import Path

from acts_hough import figure_style
from acts_hough.report import figures as F
from acts_hough.report.document import Doc
from acts_hough.report.inputs import Inputs, load_inputs
from acts_hough.report.sections.comparison import add_comparison_section
from acts_hough.report.sections.inside import add_inside_section
from acts_hough.report.sections.intro import add_intro_section
from acts_hough.report.sections.models import add_models_section
from acts_hough.report.sections.peaks import add_peaks_section
from acts_hough.report.sections.reproduce import add_reproduce_section
from acts_hough.report.sections.resolved import add_resolved_section
from acts_hough.report.sections.side_by_side import add_side_by_side_section
from acts_hough.report.sections.table3 import add_table3_section
from acts_hough.report.sections.timing import add_timing_section
from acts_hough.report.sections.tracking import add_tracking_section


class Report:
    """The report being written into ``out``; each section adds to it."""

    def __init__(self, inputs: Inputs, out: Path, pdf: bool = True):
        self.inputs = inputs
        self.out = Path(out)
        self.pdf = pdf  # each figure as PDF too (the HTML and Markdown link to it)
        self.figdir = self.out / "figures"
        self.doc = Doc(self.out)
        self.side_by_side = []  # rows: quantity, the paper's figure, the paper's value, ours, difference
        self.missing = []
        self.written = {"figures": [], "tables": []}

    # --------------------------------------------------------------- plumbing
    def fig(self, name) -> Path:
        """The path of figure ``name`` (without suffix)."""
        return self.figdir / name

    def table_path(self, name) -> Path:
        """The path of table file ``name``, its folder made."""
        path = self.out / "tables" / name
        path.parent.mkdir(parents=True, exist_ok=True)
        return path

    def plot(self, name, *args, **kw) -> Path:
        """A ratio plot (figures.ratio_plot) as figure ``name``; its PNG path."""
        png = F.ratio_plot(self.fig(name), *args, pdf=self.pdf, **kw)
        self.written["figures"].append(png)
        return png

    def pareto(self, name, *args, **kw) -> Path:
        """A Pareto plot (figures.pareto_plot) as figure ``name``; its PNG path."""
        png = F.pareto_plot(self.fig(name), *args, pdf=self.pdf, **kw)
        self.written["figures"].append(png)
        return png

    def bar_chart(self, name, *args, **kw) -> Path:
        """A bar chart (figures.bar_chart) as figure ``name``; its PNG path."""
        png = F.bar_chart(self.fig(name), *args, pdf=self.pdf, **kw)
        self.written["figures"].append(png)
        return png

    def compare_with_paper(self, quantity, ref, paper_value, ours, diff=""):
        """A row of the side-by-side table: ``ref`` is the paper's figure or table."""
        self.side_by_side.append((quantity, ref, paper_value, ours, diff))

    # ---------------------------------------------------------------- build
    def build(self) -> dict:
        figure_style.style()
        d = self.doc
        d.h(1, "Hough transform + CNN seeding: the paper's Performance section, reproduced")
        add_intro_section(self)
        add_peaks_section(self, "muon")
        add_peaks_section(self, "ttbar")
        add_inside_section(self)
        add_table3_section(self)
        add_models_section(self)
        add_tracking_section(self)
        add_resolved_section(self)
        add_comparison_section(self)
        add_timing_section(self)
        add_side_by_side_section(self)
        add_reproduce_section(self)
        if self.missing:
            d.h(2, "Missing or skipped")
            d.bullets(self.missing)
        self.out.mkdir(parents=True, exist_ok=True)
        md = self.out / "report.md"
        md.write_text(d.markdown())
        html = self.out / "report.html"
        html.write_text(d.html("Hough + CNN seeding: performance report"))
        return {"markdown": md, "html": html, "side_by_side": self.side_by_side, **self.written}


def build_report(run_dirs, out, compare=None, ttbar=None, muons=None, pdf=True) -> dict:
    """Load the runs, pick the inputs and write the report; returns what was written.

    ``ttbar`` / ``muons``: folders that override the automatic choice of the main runs;
    ``pdf``: each figure as PDF too (False: PNG only, quicker).
    """
    inputs = load_inputs(run_dirs, compare=compare, ttbar=ttbar, muons=muons)
    return Report(inputs, Path(out), pdf=pdf).build()
