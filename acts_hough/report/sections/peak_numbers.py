"""The integrated numbers of the seeding sections: the table of both stages, the reading
against the paper's text and the side-by-side rows (acts_hough.report.paper.CLAIMS)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from acts_hough import histograms as H
from acts_hough.report import numbers as N
from acts_hough.report import paper
from acts_hough.report.binned import sum_bins, worst_bin
from acts_hough.report.labels import NO_CNN, filter_label, no_cnn_suffix

C = paper.CLAIMS
#: where the peaks per particle are read at "high eta" (the paper gives no value)
HIGH_ABS_ETA = 2.5


@dataclass
class StageCounts:
    """The integrated counts of one stage (finding or filtering) over the sample."""

    efficiency: str  # technical efficiency with its interval, as the table shows it
    found: int  # reconstructable particles with a peak
    duplicates: int  # ... with more than one
    peaks: int
    fakes: int


def _stage_counts(s: dict, particles: int, events: int) -> StageCounts:
    """From a stage's summary; the particles are the finding stage's (the same particles)."""
    pe = s.get("per_event") or {}
    found = sum(pe.get("found_particles", [])) if pe else round((s.get("technical_efficiency") or 0) * particles)
    peaks = round((s.get("peaks_per_event") or 0) * events)
    return StageCounts(efficiency=N.efficiency(found, particles, 4), found=found,
                       duplicates=round((s.get("duplicate_rate") or 0) * particles),
                       peaks=peaks, fakes=round((s.get("fake_rate") or 0) * peaks))


def add_peak_numbers(report, run, which: str, ref: str) -> None:
    """The table of both stages and its reading; ``ref``: the paper's figure."""
    fi, fl = run.peaks.get(H.FINDING, {}), run.peaks.get(H.FILTERING, {})
    n = fi.get("reconstructable_particles", 0)
    cf, cl = _stage_counts(fi, n, run.events), _stage_counts(fl, n, run.events)
    rows = [
        ("Technical efficiency", cf.efficiency, cl.efficiency),
        ("Duplicate rate", N.efficiency(cf.duplicates, n, 4), N.efficiency(cl.duplicates, n, 4)),
        ("Fake rate", N.efficiency(cf.fakes, cf.peaks, 4), N.efficiency(cl.fakes, cl.peaks, 4)),
        ("Peaks per particle", N.fmt(fi.get("peaks_per_particle"), 2), N.fmt(fl.get("peaks_per_particle"), 2)),
        ("Peaks per event", N.fmt(fi.get("peaks_per_event"), 1), N.fmt(fl.get("peaks_per_event"), 1)),
        ("Reconstructable particles", str(n), str(fl.get("reconstructable_particles", n))),
    ]
    report.doc.table(["", "peak finding", filter_label(run)], rows,
                     caption=f"Integrated over the sample ({run.events} events, from summary.json)")
    # the lowest finding efficiency per variable
    worst = {}
    for var in ("eta", "pt"):
        h = run.peak_hist(H.FINDING, H.PEAK_EFFICIENCY, var)
        if h is not None:
            worst[var] = worst_bin(h)
    reading = (_muon_reading if which == "muon" else _ttbar_reading)(report, run, n, cf, cl, worst, ref)
    report.doc.p(" ".join(reading))


def _fraction(k, n):
    return k / n if n else None


def _muon_reading(report, run, n, cf, cl, worst, ref) -> list[str]:
    eff_claim = f"consistent with {C['muon_finding_eff']:g}"
    reading = [f"Peak finding finds {cf.found} of {n} reconstructable muons (efficiency {cf.efficiency}); "
               f"the paper finds an efficiency {eff_claim} everywhere."]
    lowest = [w for w in worst.values() if w]
    if lowest:
        w = min(lowest)
        reading.append(f"The lowest bin is {N.bin_value(w)} in {N.bin_range(w)}.")
    reading.append(f"{cf.fakes} of {cf.peaks} peaks are fake at peak finding"
                   + (" (the paper: none)." if cf.fakes else ", as in the paper (no fake peak)."))
    reading.append("The duplicate rate reflects the overlap of neighbouring η slices (a muon "
                   "crossing two slices gives a peak in each).")
    report.compare_with_paper("μ ⟨μ⟩=0: peak-finding technical efficiency", ref, eff_claim, cf.efficiency,
                              N.difference(_fraction(cf.found, n), C["muon_finding_eff"]))
    report.compare_with_paper("μ ⟨μ⟩=0: peak-filtering technical efficiency", ref,
                              f"consistent with {C['muon_filtering_eff']:g}", cl.efficiency + no_cnn_suffix(run),
                              N.difference(_fraction(cl.found, n), C["muon_filtering_eff"]))
    report.compare_with_paper("μ ⟨μ⟩=0: fake rate (finding)", ref, f"{C['muon_fake_rate']:g} (no fake peak)",
                              N.efficiency(cf.fakes, cf.peaks, 4),
                              f"{cf.fakes} fake peak{'' if cf.fakes == 1 else 's'} of {cf.peaks}")
    return reading


def _ttbar_reading(report, run, n, cf, cl, worst, ref) -> list[str]:
    eff_min = C["ttbar_finding_eff_min"]
    lo, hi = C["ttbar_finding_loss_abs_eta"]
    reading = [f"Peak finding: efficiency {cf.efficiency} over {n} reconstructable particles "
               f"(paper: above {eff_min:.0%}, losses under {1 - eff_min:.0%} at very low p_T and "
               f"{lo:g} < |η| < {hi:g})."]
    for var, w in worst.items():
        if w:
            where = ""
            if var == "eta":
                inside = lo <= min(abs(w[3]), abs(w[4])) and max(abs(w[3]), abs(w[4])) <= hi
                where = f" ({'inside' if inside else 'outside'} the paper's {lo:g} < |η| < {hi:g} region)"
            reading.append(f"Lowest finding bin vs {var}: {N.bin_value(w)} in {N.bin_range(w)}{where}.")
    reading.append(
        f"Fake rate {N.efficiency(cf.fakes, cf.peaks, 3)} at finding (paper ≈ {C['ttbar_finding_fake_rate']:.2f}) "
        f"and {N.efficiency(cl.fakes, cl.peaks, 3)} after filtering (paper ≈ {C['ttbar_filtering_fake_rate']:.2f}).")
    _ttbar_efficiency_sides(report, run, n, cf, cl, worst, ref)
    _ttbar_fake_sides(report, run, n, cf, cl, ref)
    return reading


def _ttbar_efficiency_sides(report, run, n, cf, cl, worst, ref) -> None:
    eff_min = C["ttbar_finding_eff_min"]
    vs = f"vs {eff_min:.2f}"
    report.compare_with_paper("ttbar: peak-finding technical efficiency", ref, f"> {eff_min:.2f}", cf.efficiency,
                              N.difference(_fraction(cf.found, n), eff_min, vs))
    loss = f"≥ {eff_min:.2f} (loss < {1 - eff_min:.0%}"
    if w := worst.get("eta"):
        report.compare_with_paper("ttbar: lowest finding efficiency bin vs η", ref, f"{loss})",
                        f"{N.bin_value(w)} at η ∈ {N.bin_range(w)}", N.difference(w[0], eff_min, vs))
    if w := worst.get("pt"):
        report.compare_with_paper("ttbar: lowest finding efficiency bin vs p_T", ref, f"{loss}, low p_T)",
                        f"{N.bin_value(w)} at p_T ∈ {N.bin_range(w)} GeV", N.difference(w[0], eff_min, vs))
    report.compare_with_paper("ttbar: peak-filtering technical efficiency", ref, "nearly preserved (≈ finding)",
                              cl.efficiency + no_cnn_suffix(run),
                              N.difference(_fraction(cl.found, n), _fraction(cf.found, n), "vs finding"))


def _ttbar_fake_sides(report, run, n, cf, cl, ref) -> None:
    at_finding, after_filtering = C["ttbar_finding_fake_rate"], C["ttbar_filtering_fake_rate"]
    report.compare_with_paper("ttbar: fake rate at peak finding", ref, f"≈ {at_finding:.2f}",
                              N.efficiency(cf.fakes, cf.peaks, 4),
                              N.difference(_fraction(cf.fakes, cf.peaks), at_finding))
    report.compare_with_paper("ttbar: fake rate after filtering", ref, f"≈ {after_filtering:.2f}",
                              N.efficiency(cl.fakes, cl.peaks, 4) + no_cnn_suffix(run),
                              N.difference(_fraction(cl.fakes, cl.peaks), after_filtering)
                              if run.has_filter else NO_CNN)
    h = run.peak_hist(H.FILTERING, H.PEAK_FAKE, "pt")
    if h is not None:
        pt_min, high_pt = C["ttbar_filtering_fake_pt_min_gev"], C["ttbar_filtering_fake_rate_pt10"]
        k, m = sum_bins(h, h.edges[:-1] >= pt_min)
        report.compare_with_paper(f"ttbar: fake rate after filtering, peak p_T > {pt_min:g} GeV", ref,
                                  f"compatible with {high_pt:g}", N.efficiency(k, m, 4) + no_cnn_suffix(run),
                                  N.difference(_fraction(k, m), high_pt) if run.has_filter else NO_CNN)
    report.compare_with_paper("ttbar: duplicate rate at peak finding", ref, "not quoted (enhanced at slice overlaps)",
                              N.efficiency(cf.duplicates, n, 4), "")


def add_peaks_per_particle_numbers(report, run, which: str, ref: str) -> None:
    """The mean peaks per particle of both stages against the paper's; ``ref``: its figure."""
    fi, fl = run.peaks.get(H.FINDING, {}), run.peaks.get(H.FILTERING, {})
    ppp_fi, ppp_fl = fi.get("peaks_per_particle"), fl.get("peaks_per_particle")
    text = (f"On average {N.fmt(ppp_fi, 2)} peaks per found particle at peak finding and "
            f"{N.fmt(ppp_fl, 2)} after filtering")
    h = run.peak_hist(H.FINDING, H.PEAKS_PER_PARTICLE, "eta")
    high = None
    if h is not None:
        peaks, particles = sum_bins(h, np.abs(h.centres) > HIGH_ABS_ETA)
        high = _fraction(peaks, particles)
        text += f"; {N.fmt(high, 2)} for |η| > {HIGH_ABS_ETA:g}"
    if which == "muon":
        low_eta, high_eta = C["muon_peaks_per_particle"], C["muon_peaks_per_particle_high_eta"]
        text += f" (paper: about {low_eta:g}, rising to {high_eta:g} at high |η|)."
        report.compare_with_paper("μ ⟨μ⟩=0: peaks per particle (finding)", ref, f"≈ {low_eta:g}",
                                  N.fmt(ppp_fi, 2), N.difference(ppp_fi, low_eta))
        report.compare_with_paper(f"μ ⟨μ⟩=0: peaks per particle at |η| > {HIGH_ABS_ETA:g} (finding)", ref,
                                  f"≈ {high_eta:g}", N.fmt(high, 2), N.difference(high, high_eta))
    else:
        claim = C["ttbar_peaks_per_particle"]
        text += f" (paper: about {claim:g})."
        report.compare_with_paper("ttbar: peaks per particle (finding)", ref, f"≈ {claim:g}", N.fmt(ppp_fi, 2),
                                  N.difference(ppp_fi, claim))
        report.compare_with_paper("ttbar: peaks per particle (filtering)", ref, f"≈ {claim:g}",
                                  N.fmt(ppp_fl, 2) + no_cnn_suffix(run),
                                  N.difference(ppp_fl, claim) if run.has_filter else NO_CNN)
    report.doc.p(text)
