"""ACTS's own seeders as branches of the chains: GridTriplet and OrthogonalTriplet with
seed-finder settings by name, TruthEstimated seeding (the upper bound) and the
AdaptiveHoughTransformSeeder, each writing ``PREFIXseeds``."""

from __future__ import annotations

import acts
import acts.examples

u = acts.UnitConstants


#: GridTriplet seed-finder settings by name; missing values are ACTS's defaults.
#: "physmon": ACTS's physmon ttbar PU200 ODD workflow
#: (CI/physmon/workflows/physmon_trackfinding_ttbar_pu200.py); "retuned": those as acts
#: PR #6132 retunes them from the ColliderML seeding survey (deltaR 20-80 mm, impactMax
#: 5 mm, sigmaScattering 3, radLengthPerSeed 0.05, |deltaZ| <= 350 mm). Neither was
#: tuned on this project's ODD and field (see ../shared/reference/anchors.md).
TRIPLET_CONFIGS = {
    "default": {},
    "physmon": dict(rMin=33 * u.mm, rMax=200 * u.mm, deltaRMin=1 * u.mm, deltaRMax=200 * u.mm,
                    collisionRegionMin=-250 * u.mm, collisionRegionMax=250 * u.mm, zMin=-2000 * u.mm,
                    zMax=2000 * u.mm, maxSeedsPerSpM=1, sigmaScattering=5, radLengthPerSeed=0.1,
                    minPt=0.5 * u.GeV, impactMax=3 * u.mm),
}
TRIPLET_CONFIGS["retuned"] = dict(TRIPLET_CONFIGS["physmon"], deltaRMin=20 * u.mm, deltaRMax=80 * u.mm,
                                  impactMax=5 * u.mm, sigmaScattering=3, radLengthPerSeed=0.05,
                                  deltaZMin=-350 * u.mm, deltaZMax=350 * u.mm)
#: "tuned": this project's, for its ODD at 2 T, from benchmarks/triplet_scan.py on ttbar
#: PU200 events of the training seeds 2501 (one change at a time from "retuned") and 2502
#: (their combinations): deltaRMin 5 mm and no |deltaZ| cut win back what "retuned" loses
#: (3 points of CKF efficiency), deltaRMax 120 mm another half point, minPt 0.7 GeV
#: halves the CKF's time (NOTES.md has the tables)
TRIPLET_CONFIGS["tuned"] = {k: v for k, v in TRIPLET_CONFIGS["retuned"].items() if k not in ("deltaZMin", "deltaZMax")}
TRIPLET_CONFIGS["tuned"].update(deltaRMin=5 * u.mm, deltaRMax=120 * u.mm, minPt=0.7 * u.GeV)


#: the triplet seeders by kind: GridTriplet, and OrthogonalTriplet (a k-d tree instead of
#: the grid; it takes the same seed-finder settings, less the grid's)
TRIPLET_ALGORITHMS = {"triplet": "GridTripletSeedingAlgorithm", "orthogonal": "OrthogonalTripletSeedingAlgorithm"}


def addTripletSeeding(
    s: acts.examples.Sequencer, setup, spacePoints: str, prefix: str = "triplet_", logLevel=None,
    config: str = "default", kind: str = "triplet",
) -> str:
    """ACTS's GridTriplet (``kind`` "orthogonal": OrthogonalTriplet) seeding in the
    detector's field, with the seed-finder settings ``config`` names in TRIPLET_CONFIGS
    ("default": ACTS's defaults, as ACTS's full_chain_odd.py)."""
    if config not in TRIPLET_CONFIGS:
        raise ValueError(f"unknown triplet configuration {config!r}; use one of {', '.join(TRIPLET_CONFIGS)}")
    algorithm = getattr(acts.examples, TRIPLET_ALGORITHMS[kind])
    known = {f for f in dir(algorithm.Config) if not f.startswith("_")}
    settings = {k: v for k, v in TRIPLET_CONFIGS[config].items() if k in known}
    alg = algorithm(
        level=acts.examples.defaultLogging(s, logLevel)(),
        inputSpacePoints=spacePoints,
        outputSeeds=f"{prefix}seeds",
        bFieldInZ=setup.bfieldT * u.T,
        **settings,
    )
    s.addAlgorithm(alg)
    return alg.config.outputSeeds


def addTruthSeeding(s: acts.examples.Sequencer, spacePoints: str, prefix: str = "truth_",
                    particleHypothesis=None, logLevel=None) -> str:
    """ACTS's TruthEstimated seeding: the space points of each selected particle (the
    upper bound of any seeder on these space points)."""
    alg = acts.examples.TruthSeedingAlgorithm(
        level=acts.examples.defaultLogging(s, logLevel)(),
        inputParticles="particles_selected",
        inputParticleMeasurementsMap="particle_measurements_map",
        inputSpacePoints=spacePoints,
        inputSimHits="simhits",
        inputMeasurementSimHitsMap="measurement_simhits_map",
        outputParticles=f"{prefix}seeded_particles",
        outputProtoTracks=f"{prefix}seeded_particle_tracks",
        outputSeeds=f"{prefix}seeds",
        outputParticleHypotheses=f"{prefix}seed_particle_hypotheses",
        **acts.examples.defaultKWArgs(particleHypothesis=particleHypothesis),
    )
    s.addAlgorithm(alg)
    return alg.config.outputSeeds


def addAdaptiveHoughSeeding(s: acts.examples.Sequencer, setup, spacePoints: str, prefix: str = "adaptive_hough_",
                            logLevel=None) -> str:
    """ACTS's AdaptiveHoughTransformSeeder with the settings ACTS's own ``addSeeding``
    gives it (acts.examples.reconstruction, SeedingAlgorithm.AdaptiveHoughTransform)."""
    cfg = acts.examples.AdaptiveHoughTransformSeeder.Config()
    cfg.inputSpacePoints = spacePoints  # a key here (pyacts 48.1), not the list addSeeding gives
    cfg.outputSeeds = f"{prefix}seeds"
    cfg.trackingGeometry = setup.trackingGeometry
    cfg.threshold = 4
    cfg.noiseThreshold = 12
    cfg.phiMinBinSize = 3.14 / (2.0 * 257.0)
    cfg.qOverPtMinBinSize = 1.1 / (2.0 * 257.0)
    cfg.qOverPtMin = 1.1
    cfg.doSecondPhase = True
    cfg.zMinBinSize = 1 * u.mm
    cfg.cotThetaMinBinSize = 0.1
    cfg.deduplicate = True
    s.addAlgorithm(acts.examples.AdaptiveHoughTransformSeeder(cfg, acts.examples.defaultLogging(s, logLevel)()))
    return cfg.outputSeeds


