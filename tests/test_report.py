"""The performance report (acts_hough.report): statistics, tables and a build from real runs.

The statistics tests are pure numpy. The build tests read two tiny runs of the real
ACTS chain committed in tests/data/chain_runs/ (2 muon-gun events at <mu> = 0 and 1
ttbar event at <mu> = 3, both seeders; made by its make_chain_runs.py), build the report
from those folders and check its tables against summary.json. One chain test makes a
run anew and checks that the chain still writes what the report reads, in the form
of the committed runs.
"""

from __future__ import annotations

import csv
import json
import math
import re
from pathlib import Path

import numpy as np
import pytest

from acts_hough.report import stats
from acts_hough.timing import timing_by_branch

ALPHA = 1.0 - stats.CL_1SIGMA  # two-sided tail of the 68.27% interval


# ------------------------------------------------------------------ statistics


def test_clopper_pearson_closed_forms():
    # k = 0: [0, 1 - (alpha/2)^(1/n)];  k = n: [(alpha/2)^(1/n), 1]
    lo, hi = stats.clopper_pearson(0, 10)
    assert lo == 0.0
    assert hi == pytest.approx(1 - (ALPHA / 2) ** (1 / 10), rel=1e-9)
    assert hi == pytest.approx(0.16824, abs=1e-4)
    lo, hi = stats.clopper_pearson(10, 10)
    assert hi == 1.0
    assert lo == pytest.approx((ALPHA / 2) ** (1 / 10), rel=1e-9)
    # symmetric case
    lo, hi = stats.clopper_pearson(5, 10)
    assert lo == pytest.approx(1 - hi, rel=1e-9)
    # n = 0: undefined
    lo, hi = stats.clopper_pearson(0, 0)
    assert math.isnan(lo) and math.isnan(hi)


def test_clopper_pearson_definition():
    """The bounds are where the binomial tail probabilities equal alpha/2 (sums of the
    binomial terms, independent of the incomplete beta function the bounds come from)."""

    def pmf(j, n, p):
        return math.exp(math.lgamma(n + 1) - math.lgamma(j + 1) - math.lgamma(n - j + 1)
                        + j * math.log(p) + (n - j) * math.log1p(-p))

    for k, n in ((3, 4), (1, 7), (95, 100), (480, 500), (9990, 10000)):
        lo, hi = stats.clopper_pearson(k, n)
        assert sum(pmf(j, n, lo) for j in range(k, n + 1)) == pytest.approx(ALPHA / 2, rel=1e-6)
        assert sum(pmf(j, n, hi) for j in range(k + 1)) == pytest.approx(ALPHA / 2, rel=1e-6)
        assert lo < k / n < hi


def test_wilson_hand_computed():
    # k=5, n=10, z=1: centre (0.5 + 1/20)/(1 + 1/10) = 0.5, half 1/1.1 * sqrt(0.025 + 0.0025)
    lo, hi = stats.wilson(5, 10)
    half = math.sqrt(0.0275) / 1.1
    assert lo == pytest.approx(0.5 - half, rel=1e-12) and hi == pytest.approx(0.5 + half, rel=1e-12)
    assert half == pytest.approx(0.150756, abs=1e-6)
    # k=0, n=4, z=1: centre (1/8)/(5/4) = 0.1, half 0.8 * sqrt(1/64) = 0.1
    lo, hi = stats.wilson(0, 4)
    assert lo == pytest.approx(0.0, abs=1e-12) and hi == pytest.approx(0.2, rel=1e-12)


def test_efficiency_arrays_and_empty_bins():
    eff, lo, hi = stats.efficiency([0, 3, 10, 0], [10, 4, 10, 0])
    assert eff[:3] == pytest.approx([0.0, 0.75, 1.0])
    assert lo[0] == 0.0 and hi[2] == 0.0  # no error beyond the physical range
    assert np.all(lo[:3] >= 0) and np.all(hi[:3] >= 0)
    assert eff[1] - lo[1] == pytest.approx(stats.clopper_pearson(3, 4)[0])
    assert math.isnan(eff[3]) and math.isnan(lo[3]) and math.isnan(hi[3])
    # Wilson on request
    e, wlo, whi = stats.efficiency(5, 10, method="wilson")
    assert whi == pytest.approx(math.sqrt(0.0275) / 1.1)


def test_nested_ratio_is_binomial():
    # 8 of 10 particles kept after filtering among 10 found: ratio 0.8 with the CP interval of 8/10
    r, lo, hi = stats.nested_ratio(8, 10)
    clo, chi = stats.clopper_pearson(8, 10)
    assert r == pytest.approx(0.8) and r - lo == pytest.approx(clo) and r + hi == pytest.approx(chi)


def test_mean_poisson_and_ratio_errors():
    # values 1, 2, 3: mean 2, sample variance 1, standard error 1/sqrt(3)
    m, e = stats.mean_and_error(6.0, 14.0, 3)
    assert m == pytest.approx(2.0) and e == pytest.approx(1 / math.sqrt(3))
    m, e = stats.mean_and_error(0, 0, 0)
    assert math.isnan(m) and math.isnan(e)
    # the paper's Table 3 convention: 1408.8 +- 5.3 per event over 50 events
    m, e = stats.poisson_per_event(1408.8 * 50, 50)
    assert m == pytest.approx(1408.8) and round(float(e), 1) == 5.3
    m, e = stats.poisson_per_event(73676.1 * 50, 50)
    assert round(float(e), 1) == 38.4
    # spread across events
    m, e = stats.per_event_mean([[1.0, 10.0], [3.0, 10.0]])
    assert m == pytest.approx([2.0, 10.0]) and e == pytest.approx([1.0, 0.0])
    # independent ratio: 0.5 +- 0.05 over 1.0 +- 0.1 -> 0.5 +- 0.5 * sqrt(0.01 + 0.01)
    r, lo, hi = stats.ratio(0.5, 0.05, 0.05, 1.0, 0.1, 0.1)
    assert r == pytest.approx(0.5) and lo == pytest.approx(0.5 * math.sqrt(0.02))


def test_timing_split_by_branch():
    rows = [("Reader:HepMC3Reader", 0.2), ("Algorithm:FatrasSimulation", 0.8),
            ("Algorithm:SpacePointMaker", 0.03), ("Algorithm:HoughSeedingAlgorithm", 1.0),
            ("Algorithm:TrackParamsEstimationAlgorithm", 0.05), ("Algorithm:TrackFindingAlgorithm", 2.0),
            ("Algorithm:SpacePointMaker", 0.01), ("Algorithm:GridTripletSeedingAlgorithm", 0.7),
            ("Algorithm:TrackParamsEstimationAlgorithm", 0.2), ("Algorithm:TrackFindingAlgorithm", 11.0),
            ("Algorithm:HoughEventCollector", 0.5)]
    br = timing_by_branch(rows)
    assert [i for i, _ in br["common"]] == ["Reader:HepMC3Reader", "Algorithm:FatrasSimulation"]
    assert [t for _, t in br["hough"]] == [0.03, 1.0, 0.05, 2.0, 0.5]
    assert [t for _, t in br["triplet"]] == [0.01, 0.7, 0.2, 11.0]


# ------------------------------------------------------------- real chain runs


CHAIN_RUNS = Path(__file__).resolve().parent / "data" / "chain_runs"


@pytest.fixture(scope="session")
def chain_runs(tmp_path_factory):
    """The committed runs (read only) and a folder for what the tests write."""
    return {"gun": CHAIN_RUNS / "gun", "ttbar": CHAIN_RUNS / "ttbar", "base": tmp_path_factory.mktemp("report")}


@pytest.fixture(scope="session")
def full_report(chain_runs):
    """Every section, PNG only (the PDFs, which double the time, are the CLI test's)."""
    from acts_hough.report import build_report

    out = chain_runs["base"] / "report"
    res = build_report([chain_runs["gun"]], out, ttbar=chain_runs["ttbar"],
                       compare=[("nominal", chain_runs["ttbar"]), ("medium", chain_runs["ttbar"])], pdf=False)
    return out, res


def _summary(path):
    return json.loads((Path(path) / "summary.json").read_text())


def test_report_builds_every_section(full_report):
    out, res = full_report
    md = (out / "report.md").read_text()
    html = (out / "report.html").read_text()
    for section in ("Seeding performance with single muons", "Seeding performance in high pile-up",
                    "Table 3", "Effect of the neural network size", "Track reconstruction performance",
                    "Timing", "side by side", "Inside the seeder", "Resolved tracks"):
        assert section in md, section
    expected = ["muon_peakeff_vs_eta", "muon_peakeff_vs_pt", "muon_peakduplicate_vs_eta",
                "muon_peakduplicate_vs_pt", "muon_peaksperparticle_vs_eta", "muon_peaksperparticle_vs_pt",
                "ttbar_peakeff_vs_eta", "ttbar_peakeff_vs_pt", "ttbar_peakduplicate_vs_eta",
                "ttbar_peakduplicate_vs_pt", "ttbar_peakfake_vs_phi", "ttbar_peakfake_vs_pt",
                "ttbar_peakfake_vs_slice", "models_peakfake_vs_slice",
                "ttbar_peaksperparticle_vs_eta", "ttbar_peaksperparticle_vs_pt",
                "models_peakeff_vs_eta", "models_peakeff_vs_pt", "models_peakfake_vs_phi", "models_peakfake_vs_pt",
                "tracking_trackeff_vs_eta", "tracking_trackeff_vs_logpt",
                "resolved_eff_vs_eta", "resolved_eff_vs_logpt",
                "timing_hough_stages", "timing_chains",
                # every branch side by side (issue 25): a Pareto plot per run with several seeders
                "comparison_ttbar_pareto", "comparison_gun_pareto"]
    for name in expected:
        f = out / "figures" / f"{name}.png"
        assert f.is_file() and f.stat().st_size > 1000, f
    # pdf=False: no PDF written, and none linked
    assert not list(out.rglob("*.pdf")) and ".pdf" not in md and ".pdf" not in html
    # every image of the HTML exists, relative to the report
    imgs = re.findall(r'<img src="([^"]+)"', html)
    inside = [i for i in imgs if "/inside/" in i]
    assert any("/plane_e" in i for i in inside) and any("/gallery_e" in i for i in inside)
    assert len(imgs) == len(expected) + len(inside)
    assert "**Plane.**" in md and "**Windows.**" in md
    assert all((out / i).is_file() for i in imgs)
    assert not any(Path(i).is_absolute() for i in imgs)
    assert "## Missing or skipped" not in md


def test_table3_agrees_with_summary(full_report, chain_runs):
    out, _ = full_report
    s = _summary(chain_runs["ttbar"])
    peaks = s["seeders"]["hough"]["peaks"]
    n_ev = s["events"]
    with (out / "tables" / "peaks_per_slice.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert [r["slice"] for r in rows] == [str(i) for i in range(13)] + ["Total"]
    for stage in ("finding", "filtering"):
        tot = peaks[stage]["peaks_per_event_by_slice"]
        true = peaks[stage]["true_peaks_per_event_by_slice"]
        for i in range(13):
            assert float(rows[i][f"{stage}_total"]) == pytest.approx(tot[i], abs=1e-3)
            assert float(rows[i][f"{stage}_true"]) == pytest.approx(true[i], abs=1e-3)
            assert float(rows[i][f"{stage}_total_err_poisson"]) == pytest.approx(
                math.sqrt(tot[i] * n_ev) / n_ev, abs=1e-3)
        assert float(rows[13][f"{stage}_total"]) == pytest.approx(peaks[stage]["peaks_per_event"], abs=1e-3)
        assert float(rows[13][f"{stage}_true"]) == pytest.approx(peaks[stage]["true_peaks_per_event"], abs=1e-3)
    # the paper's columns are the paper's
    assert float(rows[2]["paper_finding_total"]) == 17506.7
    assert float(rows[13]["paper_filtering_true"]) == 3364.6
    # the Markdown table shows the same numbers
    md = (out / "tables" / "peaks_per_slice.md").read_text()
    total = peaks["finding"]["peaks_per_event"]
    assert f"{total:.1f} ± {math.sqrt(total * n_ev) / n_ev:.1f}" in md


def test_report_numbers_agree_with_summary(full_report, chain_runs):
    out, res = full_report
    md = (out / "report.md").read_text()
    for key in ("gun", "ttbar"):
        s = _summary(chain_runs[key])
        fi = s["seeders"]["hough"]["peaks"]["finding"]
        assert f"| Peaks per event | {fi['peaks_per_event']:.1f} |" in md
        assert f"| Reconstructable particles | {fi['reconstructable_particles']} |" in md
        eff = fi["technical_efficiency"]
        assert f"| Technical efficiency | {eff:.4f}" in md
    s = _summary(chain_runs["ttbar"])
    # the chain's default: the Hough seeder with the shipped network
    model = Path(s["seeders"]["hough"]["engine"]["classifier"]).stem.removeprefix("peak_cnn_")
    for name, label in (("hough", f"Hough seeds + CNN ({model})"), ("triplet", "triplet (GridTriplet)")):
        tr = s["seeders"][name]["tracking"]
        assert f"| {label} | {s['seeders'][name]['seeding']['seeds_per_event']:.0f} |" in md
        assert f"{tr['efficiency']:.4f}" in md
    # side-by-side table: written as CSV too, one row per compared quantity
    with (out / "tables" / "side_by_side.csv").open() as f:
        side = list(csv.DictReader(f))
    assert len(side) == len(res["side_by_side"]) >= 15
    by = {r["quantity"]: r for r in side}
    tot = s["seeders"]["hough"]["peaks"]["finding"]["peaks_per_event"]
    row = by["ttbar: total peaks at finding per event"]
    assert row["paper"] == "73676.1 ± 38.4" and row["ours"].startswith(f"{tot:.1f} ± ")
    assert row["difference"].startswith(f"{tot - 73676.1:+.1f}")


def test_report_cli_and_missing_inputs(chain_runs, tmp_path):
    """Only a muon run: the ttbar sections are skipped with a note; bad folders fail cleanly."""
    from acts_hough.cli import main

    out = tmp_path / "rep"
    assert main(["report", str(chain_runs["gun"]), "-o", str(out)]) == 0
    md = (out / "report.md").read_text()
    assert "## Missing or skipped" in md
    assert "skipped: no ttbar run" in md
    assert "skipped: needs ttbar runs with at least two classifier models" in md
    assert (out / "figures" / "muon_peakeff_vs_eta.png").is_file()
    assert not (out / "figures" / "ttbar_peakeff_vs_eta.png").exists()
    # the command's default: every figure (a ratio plot, a bar chart, a Pareto plot
    # among them) as PNG and as PDF, each PDF linked from both documents
    html = (out / "report.html").read_text()
    pngs = re.findall(r"!\[[^]]*\]\(([^)]+\.png)\)", md)
    pdfs = re.findall(r"\[PDF\]\(([^)]+)\)", md)
    assert {"figures/muon_peakeff_vs_eta.png", "figures/timing_chains.png", "figures/comparison_gun_pareto.png"} \
        <= set(pngs)
    assert pdfs == [p.removesuffix(".png") + ".pdf" for p in pngs]
    assert re.findall(r'<a href="([^"]+\.pdf)">PDF</a>', html) == pdfs
    for f in pdfs:
        assert (out / f).read_bytes()[:5] == b"%PDF-" and (out / f).stat().st_size > 1000, f
    assert main(["report", str(tmp_path / "nope"), "-o", str(out)]) == 2
    assert main(["report", str(tmp_path), "-o", str(out)]) == 2  # a folder without summary.json
    # a forced main run of the wrong kind
    assert main(["report", str(chain_runs["gun"]), "--ttbar", str(chain_runs["gun"]), "-o", str(out)]) == 2
    with pytest.raises(SystemExit):
        main(["report", str(chain_runs["gun"]), "-o", str(out), "--compare", "nolabel"])


def test_hist_rebin_and_coarse():
    from acts_hough.report.binned import Hist
    from acts_hough.report.binned import coarse as _coarse

    edges = np.linspace(-3, 3, 31)
    h = Hist(edges, np.arange(30.0), np.full(30, 6.0), np.ones(30))
    r = h.rebin(2)
    assert len(r.total) == 15 and r.edges[1] == pytest.approx(-2.6)
    assert r.passed[0] == 1.0 and r.total.sum() == h.total.sum() and r.sumsq[0] == 2.0
    with pytest.raises(ValueError):
        h.rebin(7)
    (c,) = _coarse(h)  # 6 per bin: merged by 2 (12 per bin >= 10)
    assert len(c.total) == 15
    busy = Hist(edges, np.zeros(30), np.full(30, 50.0))
    assert _coarse(busy)[0] is busy  # enough entries: unchanged
    odd = Hist(np.arange(15.0), np.zeros(14), np.ones(14))
    assert len(_coarse(odd)[0].total) == 7  # 14 bins: by 2 at most


def _check_what_the_report_reads(path):
    """Peaks-per-particle histograms and per-event counts (added for the report) match the totals."""
    from acts_hough.report.runs import Run

    run = Run.load(path)
    for stage in ("finding", "filtering"):
        s = run.peaks[stage]
        for var in ("eta", "pt"):
            h = run.hist(f"hough/peaks_{stage}/peaksperparticle_vs_{var}")
            assert h is not None and h.sumsq is not None
            assert h.passed.sum() / h.total.sum() == pytest.approx(s["peaks_per_particle"])
            assert np.all(h.sumsq >= h.passed)  # integer counts: n^2 >= n
        pe = s["per_event"]
        assert len(pe["event"]) == run.events
        n = s["reconstructable_particles"]
        assert sum(pe["reconstructable_particles"]) == n
        assert sum(pe["found_particles"]) == round(s["technical_efficiency"] * n)
        assert np.sum(pe["peaks_by_slice"]) == round(s["peaks_per_event"] * run.events)
        assert np.sum(pe["true_peaks_by_slice"]) == round(s["true_peaks_per_event"] * run.events)
    assert run.hist("hough/track/trackeff_vs_LogPt") is not None
    assert run.hist("triplet/track/trackeff_vs_LogPt") is not None


@pytest.mark.parametrize("name", ["gun", "ttbar"])
def test_committed_runs_hold_what_the_report_reads(chain_runs, name):
    _check_what_the_report_reads(chain_runs[name])


def _keys(value, prefix=""):
    """The nested keys of a summary (lists of records by their first element's)."""
    if isinstance(value, dict):
        return {k for key, v in value.items() for k in {f"{prefix}{key}"} | _keys(v, f"{prefix}{key}.")}
    return set()


@pytest.mark.acts
@pytest.mark.chain
def test_chain_writes_what_the_report_reads(tmp_path):
    """A run made now: what the report reads, and the form of the committed runs (a
    chain that writes other keys makes them stale: make_chain_runs.py remakes them)."""
    pytest.importorskip("pythia8mc")
    from acts_hough.cli import main

    out = tmp_path / "gun"
    assert main(["chain", "--gun-particles", "2", "-n", "2", "--seed", "3", "--no-dataset", "--seeding", "both",
                 "-j", "1", "-q", "-o", str(out), "--cache-dir", str(tmp_path / "cache")]) == 0
    _check_what_the_report_reads(out)
    fresh, committed = (json.loads((p / "summary.json").read_text()) for p in (out, CHAIN_RUNS / "gun"))
    assert _keys(fresh) == _keys(committed), "tests/data/chain_runs/ is stale: rerun make_chain_runs.py"
    from acts_hough.seeder_config import config_from_dict, resolved

    # the config the engine ran with, in full (the committed run names its model "fast")
    assert config_from_dict(fresh["hough_config"]) == resolved(config_from_dict(committed["hough_config"]))
    assert fresh["hough_config"]["accumulator"]["bfield_tesla"] == fresh["field_T"]
    # the same events and seeds: the same figures (the times apart)
    for name in ("hough", "triplet"):
        assert fresh["seeders"][name]["seeding"]["seeds_per_event"] == \
            committed["seeders"][name]["seeding"]["seeds_per_event"]
        assert fresh["seeders"][name]["tracking"]["efficiency"] == committed["seeders"][name]["tracking"]["efficiency"]
