"""The paper's published numbers (Performance section), to compare with ours.

Source: the paper's text and its Table 3 (average peaks per event per eta slice,
50 ttbar events at <mu> = 200); figures are quoted as the text reads them.
"""

from __future__ import annotations

#: Table 3: slice -> (finding total, +-), (finding true, +-), (filtering total, +-), (filtering true, +-)
TABLE3 = {
    0: ((1408.8, 5.3), (311.1, 2.5), (565.8, 3.4), (298.7, 2.4)),
    1: ((3583.7, 8.5), (276.5, 2.4), (641.0, 3.6), (258.7, 2.3)),
    2: ((17506.7, 18.7), (342.6, 2.6), (1302.7, 5.1), (273.3, 2.3)),
    3: ((8656.2, 13.2), (301.4, 2.5), (1088.8, 4.7), (250.3, 2.2)),
    4: ((2721.7, 7.4), (251.1, 2.2), (657.4, 3.6), (229.7, 2.1)),
    5: ((1826.9, 6.0), (265.8, 2.3), (556.8, 3.3), (248.8, 2.2)),
    6: ((1669.9, 5.8), (270.4, 2.3), (540.3, 3.3), (254.6, 2.3)),
    7: ((1725.1, 5.9), (257.6, 2.3), (535.0, 3.3), (240.9, 2.2)),
    8: ((2683.2, 7.3), (248.2, 2.2), (635.4, 3.6), (223.9, 2.1)),
    9: ((8899.5, 13.3), (315.8, 2.5), (1088.1, 4.7), (247.3, 2.2)),
    10: ((18133.5, 19.0), (355.4, 2.7), (1324.5, 5.1), (276.2, 2.4)),
    11: ((3432.7, 8.3), (273.9, 2.3), (628.5, 3.5), (257.9, 2.3)),
    12: ((1428.2, 5.3), (316.5, 2.5), (565.7, 3.4), (304.3, 2.5)),
}
TABLE3_TOTAL = ((73676.1, 38.4), (3786.2, 8.7), (10129.9, 14.2), (3364.6, 8.2))
TABLE3_EVENTS = 50

#: the pile-up of the paper's ttbar sample (its single muons have none)
TTBAR_PILEUP = 200

#: figure references of the paper (labels of its LaTeX source)
FIG_MUON = "Fig. singleMuonPerformance"
FIG_MUON_PPP = "Fig. singleMuonAverageDuplication"
FIG_TTBAR = "Fig. ttBarPerformance"
FIG_TTBAR_PPP = "Fig. ttBarAverageDuplication"
FIG_MODELS = "Fig. neuralNetworkSizeImpact"
FIG_TRACKS = "Fig. ttBarTrackPerformance"
TAB_PEAKS = "Table peak_numbers_ttBar (Table 3)"

#: the paper's statements, as numbers where the text gives one; the report's sections
#: read every number they compare with from here
CLAIMS = {
    "muon_finding_eff": 1.0,  # "fully consistent with unity across the entire kinematic range"
    "muon_filtering_eff": 1.0,
    "muon_fake_rate": 0.0,  # "no fake peak has been found"
    "muon_peaks_per_particle": 2.0,  # "two peaks ... increasing to four at high eta"
    "muon_peaks_per_particle_high_eta": 4.0,
    "ttbar_finding_eff_min": 0.98,  # "marginal loss (< 2%)"
    "ttbar_finding_loss_abs_eta": (1.0, 2.0),  # where the loss is: "1 < |eta| < 2" (and very low pT)
    "ttbar_finding_fake_rate": 0.95,  # "approximately 95%"
    "ttbar_filtering_fake_rate": 0.10,  # "approximately 10%"
    "ttbar_filtering_fake_rate_pt10": 0.0,  # "compatible with zero" above 10 GeV
    "ttbar_filtering_fake_pt_min_gev": 10.0,
    "ttbar_peaks_per_particle": 3.0,  # "three peaks for every truth particle"
    "model_fake_increase": 0.20,  # "~20% increase in the fake rate" (medium, small)
    "model_eff_change": 0.0,  # the efficiency is kept
    "ckf_eff_min": 0.90,  # "above 90% throughout the entire phase space"
    "ckf_eff_low_pt": 0.96,  # "at low pT, technical efficiency reaching 96%"
}

#: the paper's reconstructable-particle selection (also the one of acts_hough.hough.metrics)
SELECTION = (
    "|v_z| <= 150 mm, pT >= 1 GeV, |eta| <= 3, >= 7 hits, >= 3 pixel hits, "
    ">= 1 hit on the first pixel layer"
)
