"""The full chains put together: generation to CKF, with one or both seeders.

The stages are in their modules, in the style of ``acts.examples.reconstruction``
(``addX(s, ...)`` returning whiteboard keys, config tuples whose None fields are
ACTS's defaults): :mod:`.simulation` (generation, Fatras), :mod:`.digitization`
(smearing, space points), :mod:`.seeding`, :mod:`.performance` (truth matching and
writers), :mod:`.tracking` (CKF, ambiguity resolution); the detector is
:mod:`.detector`'s. :func:`addSeedingBranch` adds one branch; :func:`addFullChain`
the whole chain, where generation, simulation and digitization run once and the
branches run on the same events in one Sequencer.
"""

from __future__ import annotations

import time
from collections import namedtuple

import acts.examples
from acts.examples.reconstruction import AmbiguityResolutionConfig, CkfConfig, TrackSelectorConfig

from acts_hough import HoughConfig
from acts_hough import histograms as H
from acts_hough.acts import digitization, performance, seeding, simulation, tracking
from acts_hough.acts.collect import EventCollector
from acts_hough.acts.detector import DetectorSetup, OptionError, hough_volumes
from acts_hough.acts.record import HoughRunRecord
from acts_hough.acts.seeding import Seeder

#: what addSeedingBranch made: the seeder, the whiteboard keys of the branch
#: (``resolvedTracks`` None without ambiguity resolution) and its performance writers
#: (``{"seed": w, "track": w[, "resolved": w]}``, PythonPatternRecognitionPerformanceWriter)
Branch = namedtuple("Branch", ["seeder", "spacePoints", "seeds", "trackParameters", "tracks",
                               "resolvedTracks", "writers"])

#: what addFullChain made: the detector, the events (a GenerationConfig and what
#: addGeneration made, in generation_s seconds), the branches by seeder name, the run
#: record of the Hough seeder and the collector, the ambiguity resolution's config
ChainRun = namedtuple("ChainRun", ["setup", "events", "generation", "generated", "generation_s", "branches",
                                   "record", "ambiguity"])


def addSeedingBranch(
    s: acts.examples.Sequencer,
    setup: DetectorSetup,
    seeder: Seeder | str,
    spacePoints: str,
    houghConfig: HoughConfig | None = None,
    record: HoughRunRecord | None = None,
    ckf: CkfConfig | None = None,
    selection: TrackSelectorConfig | None = tracking.TRACK_SELECTION,
    ambiguity: AmbiguityResolutionConfig | None = tracking.ODD_AMBIGUITY,
    particleHypothesis=None,
    tripletConfig: str = "default",
    logLevel=None,
) -> Branch:
    """One seeding branch (keys prefixed ``hough_`` or ``triplet_``): seeds, parameter
    estimation, CKF (``ckf`` None: :func:`~acts_hough.acts.tracking.ckf_config`), the
    greedy ambiguity resolution (None: none) and their performance writers.

    ``houghConfig`` and ``record`` are the Hough seeder's
    (:func:`~acts_hough.acts.seeding.addHoughSeeding`), ``tripletConfig`` the triplet
    seeder's settings by name (:data:`~acts_hough.acts.seeding.TRIPLET_CONFIGS`).
    """
    try:
        seeder = Seeder(seeder)
    except ValueError:
        raise OptionError(f"unknown seeder {seeder!r}; use hough or triplet") from None
    prefix = seeder.prefix
    if seeder is Seeder.Hough:
        seeds = seeding.addHoughSeeding(s, spacePoints, f"{prefix}seeds", config=houghConfig,
                                        record=record, logLevel=logLevel)
    else:
        seeds = seeding.addTripletSeeding(s, setup, spacePoints, prefix, logLevel=logLevel, config=tripletConfig)
    params, _ = seeding.addParamsEstimation(s, setup, seeds, prefix, particleHypothesis=particleHypothesis,
                                            logLevel=logLevel)
    writers = {H.SEED: performance.addSeedPerformance(s, setup, prefix, logLevel=logLevel)}
    tracks = tracking.addCkf(s, setup, prefix, ckf, selection, logLevel=logLevel)
    writers[H.TRACK] = performance.addTrackPerformance(s, tracks, f"{prefix}ckf", H.TRACK, logLevel)
    resolved = None
    if ambiguity is not None:
        resolved = tracking.addAmbiguityResolution(s, prefix, ambiguity, logLevel=logLevel)
        writers[H.RESOLVED] = performance.addTrackPerformance(s, resolved, f"{prefix}ambi", H.RESOLVED,
                                                              logLevel)
    return Branch(seeder, spacePoints, seeds, params, tracks, resolved, writers)


def addFullChain(
    s: acts.examples.Sequencer,
    setup: DetectorSetup,
    nEvents: int,
    generation: simulation.GenerationConfig,
    cacheDir,
    outputDir,
    seeders=(Seeder.Hough, Seeder.Triplet),
    houghConfig: HoughConfig | None = None,
    ambiguity: AmbiguityResolutionConfig | None = tracking.ODD_AMBIGUITY,
    keepDataset: bool = True,
    progress=None,
    tripletConfig: str = "default",
    logLevel=None,
) -> ChainRun:
    """Generation, simulation, digitization, the branches of ``seeders`` (the Hough
    seeder's space points on every tracker layer, the triplet seeder's on the
    detector's pixel selection) and the EventCollector (``keepDataset``: the dataset's
    rows; ``progress`` is called once per event). The Hough seeder runs ``houghConfig``,
    the triplet seeder the settings named ``tripletConfig``."""
    rnd = acts.examples.RandomNumbers(seed=generation.seed)
    t0 = time.perf_counter()
    generated = simulation.addGeneration(s, rnd, cacheDir, nEvents, generation, logLevel=logLevel)
    generation_s = time.perf_counter() - t0
    simulation.addSimulation(s, setup, rnd, logLevel=logLevel)
    digitization.addDigitization(s, setup, rnd, outputDir, logLevel=logLevel)
    single, stereo = hough_volumes(setup)
    houghSpacePoints = digitization.addSpacePoints(s, setup, single, "hough_spacepoints", stripVolumes=stereo,
                                                   logLevel=logLevel)
    record = HoughRunRecord(keep_engine_output=True)
    hypothesis = None if generation.ttbar else simulation.particle_hypothesis(generation.gunSpecies)
    branches = {}
    for seeder in map(Seeder, seeders):
        if seeder is Seeder.Hough:
            sp = houghSpacePoints
        else:
            sp = digitization.addSpacePoints(s, setup, setup.tripletSelection, "triplet_spacepoints",
                                             logLevel=logLevel)
        branches[seeder.value] = addSeedingBranch(
            s, setup, seeder, sp, houghConfig=houghConfig, record=record, ambiguity=ambiguity,
            particleHypothesis=hypothesis, tripletConfig=tripletConfig, logLevel=logLevel,
        )
    s.addAlgorithm(EventCollector(
        record, keepDataset=keepDataset,
        inputSpacePoints=None if Seeder.Hough.value in branches else houghSpacePoints,
        level=acts.examples.defaultLogging(s, logLevel)(), progress=progress,
    ))
    return ChainRun(setup, nEvents, generation, generated, generation_s, branches, record, ambiguity)
