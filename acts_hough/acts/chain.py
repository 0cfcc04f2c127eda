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

import acts
import acts.examples
from acts.examples.reconstruction import AmbiguityResolutionConfig, CkfConfig, TrackSelectorConfig

from acts_hough import HoughConfig
from acts_hough import histograms as H
from acts_hough.acts import digitization, performance, seeding, simulation, stock_seeders, tracking
from acts_hough.acts.collect import EventCollector
from acts_hough.acts.detector import DetectorSetup, OptionError, hough_volumes
from acts_hough.acts.record import HoughRunRecord
from acts_hough.acts.seeding import BranchSpec, Seeder
from acts_hough.acts.vertexing import addVertexing

#: what addSeedingBranch made: the seeder, the whiteboard keys of the branch
#: (``resolvedTracks`` None without ambiguity resolution) and its performance writers
#: (``{"seed": w, "track": w[, "resolved": w]}``, PythonPatternRecognitionPerformanceWriter)
#: (and ``vertices``: the folder of its vertices' CSV files, None without vertexing)
Branch = namedtuple("Branch", ["spec", "spacePoints", "seeds", "trackParameters", "tracks",
                               "resolvedTracks", "writers", "vertices"], defaults=(None,))

#: what addFullChain made: the detector, the events (a GenerationConfig and what
#: addGeneration made, in generation_s seconds), the branches by seeder name, the run
#: record of the Hough seeder and the collector, the ambiguity resolution's config
#: the branches that could not be set up, by name, with the reason, and why the
#: vertexing was left out (None: it ran, or was not asked for)
ChainRun = namedtuple("ChainRun", ["setup", "events", "generation", "generated", "generation_s", "branches",
                                   "record", "ambiguity", "failed", "vertexing_skipped"], defaults=({}, None))

#: why an electron gun's branches have no vertexing
ELECTRON_VERTEXING = ("electron hypothesis: the brem-aware finder's track covariances are not invertible for "
                      "the vertex fit (one vertex per event)")


def addSeedingBranch(
    s: acts.examples.Sequencer,
    setup: DetectorSetup,
    seeder: BranchSpec | Seeder | str,
    spacePoints: str,
    houghConfig: HoughConfig | None = None,
    record: HoughRunRecord | None = None,
    ckf: CkfConfig | None = None,
    selection: TrackSelectorConfig | None = tracking.TRACK_SELECTION,
    ambiguity: AmbiguityResolutionConfig | None = tracking.ODD_AMBIGUITY,
    particleHypothesis=None,
    tripletConfig: str = "default",
    hardScatter: bool = False,
    paramEstimationSpacePoints=None,
    logLevel=None,
) -> Branch:
    """One seeding branch (keys prefixed by its name: ``hough_``, ``triplet_``, ...): seeds,
    parameter estimation, CKF (``ckf`` None: :func:`~acts_hough.acts.tracking.ckf_config`),
    the greedy ambiguity resolution (None: none) and their performance writers.

    ``seeder``: a :class:`~acts_hough.acts.seeding.BranchSpec`, or a seeder's name with
    ``tripletConfig`` its settings. ``houghConfig`` and ``record`` are the
    Hough seeder's (:func:`~acts_hough.acts.seeding.addHoughSeeding`). ``hardScatter``:
    also the resolved (else CKF) tracks' performance on the hard-scatter particles
    alone (:func:`~acts_hough.acts.performance.addHardScatterSelection` made them).
    ``paramEstimationSpacePoints``: the seeds' points the parameters are estimated from
    (an ``acts.examples.SeedSpacePointSelection``; None: ACTS's, the first three; a
    truth seed always takes a spread triplet).
    """
    spec = _spec(seeder, tripletConfig)
    prefix, kind = spec.prefix, spec.seeder
    if kind is Seeder.Hough:
        seeds = seeding.addHoughSeeding(s, spacePoints, f"{prefix}seeds", config=houghConfig,
                                        record=record, logLevel=logLevel,
                                        trackingGeometry=setup.trackingGeometry, field=setup.field)
    elif kind.takes_triplet_config:
        seeds = stock_seeders.addTripletSeeding(s, setup, spacePoints, prefix, logLevel=logLevel,
                                                config=spec.triplet_config, kind=kind.value)
    elif kind is Seeder.Truth:
        seeds = stock_seeders.addTruthSeeding(s, spacePoints, prefix, particleHypothesis, logLevel=logLevel)
    else:
        seeds = stock_seeders.addAdaptiveHoughSeeding(s, setup, spacePoints, prefix, logLevel=logLevel)
    # a truth seed holds all of its particle's points, two of them often on one layer's
    # overlapping modules: the first three give no direction, a spread triplet does
    points = acts.examples.SeedSpacePointSelection.SpreadTriplet if kind is Seeder.Truth else paramEstimationSpacePoints
    params, _ = seeding.addParamsEstimation(s, setup, seeds, prefix, particleHypothesis=particleHypothesis,
                                            spacePointSelection=points, logLevel=logLevel)
    writers = {H.SEED: performance.addSeedPerformance(s, setup, prefix, logLevel=logLevel)}
    tracks = tracking.addCkf(s, setup, prefix, ckf, selection, logLevel=logLevel)
    writers[H.TRACK] = performance.addTrackPerformance(s, tracks, f"{prefix}ckf", H.TRACK, logLevel)
    resolved = None
    if ambiguity is not None:
        resolved = tracking.addAmbiguityResolution(s, prefix, ambiguity, logLevel=logLevel)
        writers[H.RESOLVED] = performance.addTrackPerformance(s, resolved, f"{prefix}ambi", H.RESOLVED,
                                                              logLevel)
    if hardScatter:
        writers[H.HARD_SCATTER] = performance.addTrackPerformance(
            s, resolved or tracks, f"{prefix}hs", H.HARD_SCATTER, logLevel,
            particles=performance.HARD_SCATTER_PARTICLES)
    return Branch(spec, spacePoints, seeds, params, tracks, resolved, writers)


def _spec(seeder, triplet_config: str) -> BranchSpec:
    if isinstance(seeder, BranchSpec):
        return seeder
    try:
        kind = Seeder(seeder)
    except ValueError:
        raise OptionError(f"unknown seeder {seeder!r}; use one of {', '.join(x.value for x in Seeder)}") from None
    return BranchSpec(kind.value, kind, triplet_config if kind.takes_triplet_config else None)


def addFullChain(
    s: acts.examples.Sequencer,
    setup: DetectorSetup,
    nEvents: int,
    generation: simulation.GenerationConfig,
    cacheDir,
    outputDir,
    seeders=("hough", "triplet"),
    houghConfig: HoughConfig | None = None,
    ambiguity: AmbiguityResolutionConfig | None = tracking.ODD_AMBIGUITY,
    keepDataset: bool = True,
    progress=None,
    tripletConfig: str = "default",
    vertexing: bool = True,
    logLevel=None,
) -> ChainRun:
    """Generation, simulation, digitization, the branches of ``seeders`` (BranchSpecs or
    seeders' names; the Hough seeders' space points on every tracker layer, the
    triplet and truth seeders' on the detector's pixel selection) and the EventCollector (``keepDataset``:
    the dataset's rows; ``progress`` is called once per event). The Hough seeder runs
    ``houghConfig``, a triplet seeder named without a BranchSpec the settings named
    ``tripletConfig``. ``vertexing``: the AMVF on each branch's resolved (else CKF)
    tracks (acts_hough.acts.vertexing), not on an electron gun's (without pile-up:
    the brem-aware finder's tracks carry covariances the vertex fit cannot invert, and
    its floating-point exceptions would stop the chain; the event has one vertex). A branch that cannot be set up (a missing configuration, an
    ACTS error) is left out and named in ``failed`` with the reason; the others run."""
    rnd = acts.examples.RandomNumbers(seed=generation.seed)
    t0 = time.perf_counter()
    generated = simulation.addGeneration(s, rnd, cacheDir, nEvents, generation, logLevel=logLevel)
    generation_s = time.perf_counter() - t0
    simulation.addSimulation(s, setup, rnd, logLevel=logLevel)
    digitization.addDigitization(s, setup, rnd, outputDir, logLevel=logLevel)
    hardScatter = generation.pileup > 0  # the hard scatter's own figures beside all particles'
    if hardScatter:
        performance.addHardScatterSelection(s, logLevel=logLevel)
    single, stereo = hough_volumes(setup)
    houghSpacePoints = digitization.addSpacePoints(s, setup, single, "hough_spacepoints", stripVolumes=stereo,
                                                   logLevel=logLevel)
    record = HoughRunRecord(keep_engine_output=True)
    hypothesis_name = "muon" if generation.ttbar else simulation.particle_hypothesis_name(generation.gunSpecies,
                                                                                           generation.pileup)
    hypothesis = None if generation.ttbar else getattr(acts.ParticleHypothesis, hypothesis_name)
    electrons = hypothesis_name == "electron"
    skipped = ELECTRON_VERTEXING if vertexing and electrons else None
    branches, failed = {}, {}
    pixelSpacePoints = None
    for spec in (_spec(x, tripletConfig) for x in seeders):
        if spec.seeder in (Seeder.Hough, Seeder.AdaptiveHough):  # both want every tracker layer
            sp = houghSpacePoints
        else:
            if pixelSpacePoints is None:
                pixelSpacePoints = digitization.addSpacePoints(s, setup, setup.tripletSelection,
                                                               "triplet_spacepoints", logLevel=logLevel)
            sp = pixelSpacePoints
        try:
            branch = addSeedingBranch(
                s, setup, spec, sp, houghConfig=houghConfig, record=record, ambiguity=ambiguity,
                particleHypothesis=hypothesis, hardScatter=hardScatter, logLevel=logLevel,
                # the brem-aware finder's stepper divides by zero on some Hough seeds of
                # electrons estimated from their first three points (issue 25): a spread
                # triplet (the same three points for a triplet seed)
                paramEstimationSpacePoints=acts.examples.SeedSpacePointSelection.SpreadTriplet
                if electrons else None,
            )
            if vertexing and skipped is None:
                tracks = branch.resolvedTracks or branch.tracks
                branch = branch._replace(vertices=addVertexing(s, setup, spec.prefix, tracks, outputDir,
                                                               logLevel=logLevel))
            branches[spec.name] = branch
        except (RuntimeError, ValueError, TypeError, AttributeError) as exc:
            if spec.seeder is Seeder.Hough:
                raise  # the seeder under test: its errors are the user's to see
            failed[spec.name] = f"{type(exc).__name__}: {exc}"
    s.addAlgorithm(EventCollector(
        record, keepDataset=keepDataset,
        inputSpacePoints=None if Seeder.Hough.value in branches else houghSpacePoints,
        level=acts.examples.defaultLogging(s, logLevel)(), progress=progress,
    ))
    return ChainRun(setup, nEvents, generation, generated, generation_s, branches, record, ambiguity, failed,
                    skipped)
