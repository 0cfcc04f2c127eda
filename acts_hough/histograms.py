"""The names in a chain's performance.root: the contract between the chain, which writes
the histograms (acts_hough.acts.outputs), and the report, which reads them
(acts_hough.report.runs).

It imports nothing, so that the report runs where acts is not installed.

Every ratio histogram NAME comes with its parts NAME_passed and NAME_total (numerator
and denominator per bin: the report computes exact intervals from them, not from the
ratio's errors) and, for a mean per particle, NAME_sumsq (the sum of squares).
"""

from __future__ import annotations

#: the file's name in a chain output folder (summary.json's "histograms" says so too)
FILE_NAME = "performance.root"

#: the parts of a ratio histogram, appended to its name
PASSED, TOTAL, SUMSQ = "_passed", "_total", "_sumsq"

#: the seeding branches of the chain, the first level of the names
HOUGH, TRIPLET = "hough", "triplet"

#: labels of ACTS's performance writers (the second level): seeds, CKF tracks, resolved
#: tracks; ACTS names each writer's efficiency histogram LABELeff_vs_VARIABLE
SEED, TRACK, RESOLVED, HARD_SCATTER = "seed", "track", "resolved", "hard_scatter"
#: the variables of the writers' 1D histograms
WRITER_VARIABLES = ("eta", "pT", "phi", "LogPt")

#: the stages of the Hough seeder's peaks: found in the plane, kept by the classifier
FINDING, FILTERING = "finding", "filtering"

#: the peak quantities (the stem of a name)
PEAK_EFFICIENCY = "peakeff"
PEAK_DUPLICATE = "peakduplicate"
PEAK_FAKE = "peakfake"
PEAKS_PER_PARTICLE = "peaksperparticle"  # a mean: also has the _sumsq part
#: the variables of each peak quantity: the particle's (eta, pt, phi) for the efficiency,
#: the duplicates and the peaks per particle; the peak's own (pt, phi) for the fakes,
#: which have no particle
PEAK_VARIABLES = {
    PEAK_EFFICIENCY: ("eta", "pt", "phi"),
    PEAK_DUPLICATE: ("eta", "pt", "phi"),
    PEAKS_PER_PARTICLE: ("eta", "pt"),
    PEAK_FAKE: ("pt", "phi"),
}


def peak_histogram(stage: str, quantity: str, variable: str) -> str:
    """``hough/peaks_STAGE/QUANTITY_vs_VARIABLE``."""
    return f"{HOUGH}/peaks_{stage}/{quantity}_vs_{variable}"


def vertexing_histogram(branch: str) -> str:
    """``BRANCH/vertexing/hseff_vs_hsparticles``: the hard-scatter vertex efficiency vs
    the hard-scatter vertex's selected particles."""
    return f"{branch}/vertexing/hseff_vs_hsparticles"


def writer_histogram(branch: str, label: str, name: str) -> str:
    """``BRANCH/LABEL/NAME``: the histogram NAME of ACTS's LABEL writer in BRANCH."""
    return f"{branch}/{label}/{name}"


def writer_efficiency(branch: str, label: str, variable: str) -> str:
    """The efficiency of ACTS's LABEL writer in BRANCH vs VARIABLE."""
    return writer_histogram(branch, label, f"{label}eff_vs_{variable}")


def part(name: str, suffix: str) -> str:
    """The PASSED, TOTAL or SUMSQ part of the ratio histogram ``name``."""
    return f"{name}{suffix}"
