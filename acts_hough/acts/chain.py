"""ACTS-style helpers for the full chains: ``addSomething(s, ...)`` with config tuples.

In the spirit of ``acts.examples.reconstruction`` / ``simulation`` (which these use
where they fit): detector, HepMC3 generation, Fatras, smearing digitization, space
points, the two seeding branches (Hough and GridTriplet) with identical parameter
estimation, CKF and performance writers. Every whiteboard key of a seeding branch
carries its prefix (``hough_``, ``triplet_``), so both run on the same events in one
Sequencer.
"""

from __future__ import annotations

import logging
from collections import namedtuple
from pathlib import Path

import acts
import acts.examples
from acts.examples.reconstruction import AmbiguityResolutionConfig
from acts.examples.simulation import (
    ParticleSelectorConfig,
    addDigiParticleSelection,
    addDigitization,
    addFatras,
    addGenParticleSelection,
)

from acts_hough import HoughConfig
from acts_hough.acts import digitization, generation
from acts_hough.acts.algorithm import HoughSeedingAlgorithm
from acts_hough.atomic import write_text

log = logging.getLogger(__name__)
u = acts.UnitConstants

BFIELD_T = 2.0

DetectorSetup = namedtuple(
    "DetectorSetup",
    [
        "name",  # what ran: "generic" or "odd-dd4hep"
        "requested",  # what the user asked for
        "detector",
        "trackingGeometry",
        "decorators",
        "field",
        "profile",  # acts_hough detector profile name
        "volumes",  # dict: pixel / short_strip / long_strip -> volume ids
        "note",
    ],
)

GenerationConfig = namedtuple(
    "GenerationConfig",
    [
        "ttbar",  # bool: Pythia8 ttbar hard scatter, else the muon gun
        "pileup",  # mean pile-up (Poisson); 0 for none
        "gunParticles",
        "gunPtRange",  # GeV
        "gunEtaRange",
        "vertexSigmaZ",  # mm
        "vertexSigmaXY",  # mm
        "vertexSigmaT",  # ns
        "seed",
        "gunSpecies",  # names of generation.GUN_SPECIES: ("mu",), ("e-",), ("e-", "pi"), ...
    ],
    defaults=[False, 0.0, 4, (1.0, 100.0), (-3.0, 3.0), 55.5, 0.0125, 0.0, 42, ("mu",)],
)


def particleHypothesisName(species) -> str:
    """The hypothesis of the track parameters: "electron" for an electron gun (so that
    the CKF's brem-aware finder runs), else "muon", as ACTS's ODD chain."""
    return "electron" if species and all(sp.startswith("e") for sp in species) else "muon"


def particleHypothesis(species) -> acts.ParticleHypothesis:
    return getattr(acts.ParticleHypothesis, particleHypothesisName(species))

CkfSetup = namedtuple(
    "CkfSetup",
    [
        "chi2CutOffMeasurement",
        "chi2CutOffOutlier",
        "numMeasurementsCutOff",
        "seedDeduplication",
        "stayOnSeed",
        "maxPixelHoles",
        "maxStripHoles",
    ],
    defaults=[15.0, 25.0, 10, True, True, 1, 2],
)

TrackSelection = namedtuple(
    "TrackSelection",
    ["ptMin", "absEtaMax", "loc0Max", "minMeasurements", "maxHoles", "maxOutliers"],
    defaults=[1.0, 3.0, 4.0, 7, 2, 2],
)

#: initial covariance of the estimated parameters, as ACTS's full_chain_odd.py
PARAM_ESTIMATION = dict(
    initialSigmas=[
        1 * u.mm,
        1 * u.mm,
        1 * u.degree,
        1 * u.degree,
        0 * u.e / u.GeV,
        1 * u.ns,
    ],
    initialSigmaQoverPt=0.1 * u.e / u.GeV,
    initialSigmaPtRel=0.1,
    initialVarInflation=[1.0] * 6,
)


#: the greedy ambiguity resolution of ACTS's full_chain_odd.py (None: ACTS's default)
ODD_AMBIGUITY = AmbiguityResolutionConfig(maximumSharedHits=3, maximumIterations=1000000, nMeasurementsMin=7)


class OptionError(ValueError):
    """A bad option (the CLI turns it into an argparse error)."""


# --------------------------------------------------------------------------- detector


def getDetector(name: str = "generic") -> DetectorSetup:
    """The detector, its tracking geometry and a 2 T field.

    ``generic``: ACTS's Generic detector (ODD layout, volumes 7-9/12-14/16-18).
    ``odd-dd4hep``: the real ODD through DD4hep, where the installed acts has it.
    ``odd``: the ODD tracker built in Python without DD4hep (:mod:`acts_hough.detectors.odd`),
    the ODD's volume and layer ids.
    """
    field = acts.ConstantBField(acts.Vector3(0.0, 0.0, BFIELD_T * u.T))
    if name == "generic":
        det = acts.examples.GenericDetector()
        return DetectorSetup(
            "generic", name, det, det.trackingGeometry(), det.contextDecorators(), field,
            "generic", digitization.VOLUMES["generic"],
            "ACTS Generic detector (ODD-like layer layout)",
        )
    if name == "odd":
        from acts_hough.detectors.odd import build_odd

        odd = build_odd(bfield_tesla=BFIELD_T)
        return DetectorSetup(
            "odd", name, odd.detector, odd.trackingGeometry, [], odd.field,
            "odd", digitization.VOLUMES["odd"],
            "Open Data Detector tracker built in Python without DD4hep (acts_hough.detectors.odd)",
        )
    if name == "odd-dd4hep":
        try:
            import importlib

            importlib.import_module("acts.examples.dd4hep")
            getOpenDataDetector = importlib.import_module("acts.examples.odd").getOpenDataDetector

            det = getOpenDataDetector()
        except Exception as exc:  # stubs in the pyacts wheel raise on use
            raise OptionError(
                "--detector odd-dd4hep needs an acts build with DD4hep and the ODD "
                f"(the installed acts has none: {type(exc).__name__}: {exc}); "
                "use --detector generic"
            ) from exc
        return DetectorSetup(
            "odd-dd4hep", name, det, det.trackingGeometry(), det.contextDecorators(), field,
            "odd", digitization.VOLUMES["odd"], "Open Data Detector (DD4hep)",
        )
    raise OptionError(f"unknown detector {name!r}; use odd, odd-dd4hep or generic")


# ------------------------------------------------------------------------- generation


def generationInputs(cacheDir, nEvents: int, cfg: GenerationConfig):
    """HepMC3 files (generated or cached) and HepMC3Reader inputs for ``cfg``."""
    import acts.examples.hepmc3 as hepmc3

    if cfg.ttbar:
        hard = generation.generate(cacheDir, generation.TTBAR, cfg.seed, nEvents)
        label = "ttbar"
    else:
        gun = generation.ParticleGun(
            cfg.gunParticles, tuple(cfg.gunPtRange), tuple(cfg.gunEtaRange), tuple(cfg.gunSpecies)
        )
        hard = generation.generate(cacheDir, gun, cfg.seed, nEvents)
        label = f"{gun.label} ({cfg.gunParticles} per event, pT {cfg.gunPtRange[0]:g}-{cfg.gunPtRange[1]:g} GeV)"
    inputs = [hepmc3.HepMC3Reader.Input.Fixed(str(hard), 1)]
    files = {"hard_scatter": str(hard)}
    if cfg.pileup > 0:
        n_pu = generation.pileup_events_needed(nEvents, cfg.pileup)
        pu = generation.generate(cacheDir, generation.SOFTQCD, cfg.seed, n_pu)
        inputs.append(hepmc3.HepMC3Reader.Input.Poisson(str(pu), float(cfg.pileup)))
        files["pileup"] = str(pu)
        label += f" + <mu> = {cfg.pileup:g} pile-up"
    return inputs, files, label


def addGeneration(
    s: acts.examples.Sequencer,
    rnd: acts.examples.RandomNumbers,
    cacheDir,
    nEvents: int,
    cfg: GenerationConfig | None = None,
    logLevel=None,
):
    """HepMC3Reader (hard scatter + pile-up, beam spot) and the HepMC3 -> particle converter.

    Returns a label of the sample and the HepMC3 files used.
    """
    import acts.examples.hepmc3 as hepmc3

    level = acts.examples.defaultLogging(s, logLevel)()
    cfg = cfg or GenerationConfig()
    inputs, files, label = generationInputs(cacheDir, nEvents, cfg)
    vtxGen = acts.examples.GaussianVertexGenerator(
        mean=acts.Vector4(0, 0, 0, 0),
        stddev=acts.Vector4(
            cfg.vertexSigmaXY * u.mm,
            cfg.vertexSigmaXY * u.mm,
            cfg.vertexSigmaZ * u.mm,
            cfg.vertexSigmaT * u.ns,
        ),
    )
    s.addReader(
        hepmc3.HepMC3Reader(
            inputs=inputs,
            level=level,
            outputEvent="hepmc3_event",
            randomNumbers=rnd,
            vertexGenerator=vtxGen,
            numEvents=nEvents,
        )
    )
    conv = hepmc3.HepMC3InputConverter(
        level=level,
        inputEvent="hepmc3_event",
        outputParticles="particles_generated",
        outputVertices="vertices_generated",
        mergePrimaries=False,
    )
    s.addAlgorithm(conv)
    s.addWhiteboardAlias("particles", "particles_generated")
    s.addWhiteboardAlias("vertices_truth", "vertices_generated")
    s.addWhiteboardAlias("particles_generated_selected", "particles_generated")
    return label, files


# ------------------------------------------------------------------ simulation + digi


def addSimulation(
    s: acts.examples.Sequencer,
    setup: DetectorSetup,
    rnd: acts.examples.RandomNumbers,
    digiConfigFile,
    logLevel=None,
) -> None:
    """Generator-level selection, Fatras (with interactions), smearing digitization and
    the reconstructable-particle selection (``particles_selected``)."""
    addGenParticleSelection(
        s,
        ParticleSelectorConfig(
            rho=(0.0, 24 * u.mm),
            absZ=(0.0, 1.0 * u.m),
            eta=(-3.0, 3.0),
            pt=(150 * u.MeV, None),
            removeNeutral=True,
        ),
        logLevel=logLevel,
    )
    addFatras(
        s, setup.trackingGeometry, setup.field, rnd=rnd, enableInteractions=True,
        logLevel=logLevel,
    )
    addDigitization(
        s, setup.trackingGeometry, setup.field, digiConfigFile=str(digiConfigFile), rnd=rnd,
        logLevel=logLevel,
    )
    addDigiParticleSelection(
        s,
        ParticleSelectorConfig(
            pt=(1.0 * u.GeV, None),
            eta=(-3.0, 3.0),
            measurements=(9, None),
            removeNeutral=True,
        ),
        logLevel=logLevel,
    )


def geometrySelection(selection):
    """GeometryIdentifiers of ``selection`` (volume ids or (volume, layer) pairs), sorted."""
    keys = sorted(
        {(int(v), 0) if not isinstance(v, (tuple, list)) else (int(v[0]), int(v[1])) for v in selection}
    )
    return [acts.GeometryIdentifier(volume=v, layer=l_) for v, l_ in keys]


def addSpacePoints(
    s: acts.examples.Sequencer,
    setup: DetectorSetup,
    volumes,
    outputSpacePoints: str,
    stripVolumes=(),
    logLevel=None,
) -> str:
    """One space point per measurement on ``volumes`` (volume ids or (volume, layer)
    pairs; sorted, so points come out ordered by layer key, which the fast conversion
    relies on), plus stereo space points from the double-sided modules of
    ``stripVolumes`` (two 1D measurements each, the paper's long-strip points)."""
    level = acts.examples.defaultLogging(s, logLevel)()
    selection = geometrySelection(volumes)
    alg = acts.examples.SpacePointMaker(
        level=level,
        inputMeasurements="measurement_subset",
        outputSpacePoints=outputSpacePoints,
        trackingGeometry=setup.trackingGeometry,
        geometrySelection=selection,
        stripGeometrySelection=geometrySelection(stripVolumes) if stripVolumes else [],
    )
    s.addAlgorithm(alg)
    return outputSpacePoints


# --------------------------------------------------------------------------- seeding


def addTripletSeeding(
    s: acts.examples.Sequencer, spacePoints: str, prefix: str = "triplet_", logLevel=None
) -> str:
    """ACTS GridTriplet seeding with its default configuration (as full_chain_odd.py)."""
    level = acts.examples.defaultLogging(s, logLevel)()
    alg = acts.examples.GridTripletSeedingAlgorithm(
        level=level,
        inputSpacePoints=spacePoints,
        outputSeeds=f"{prefix}seeds",
        bFieldInZ=BFIELD_T * u.T,
    )
    s.addAlgorithm(alg)
    return alg.config.outputSeeds


def addHoughBranchSeeding(
    s: acts.examples.Sequencer,
    spacePoints: str,
    prefix: str = "hough_",
    config: HoughConfig | None = None,
    model=None,
    keepEvents: bool = True,
    logLevel=None,
) -> HoughSeedingAlgorithm:
    level = acts.examples.defaultLogging(s, logLevel)()
    alg = HoughSeedingAlgorithm(
        inputSpacePoints=spacePoints,
        outputSeeds=f"{prefix}seeds",
        config=config,
        model=model,
        level=level,
        keepEvents=keepEvents,
    )
    s.addAlgorithm(alg)
    return alg


def addParamsEstimation(
    s: acts.examples.Sequencer, setup: DetectorSetup, seeds: str, prefix: str, logLevel=None,
    particleHypothesis=None,
):
    """Track parameters of the seeds, as ACTS's full_chain_odd.py estimates them (muon
    hypothesis unless one is given: the CKF's brem-aware finder follows an electron's)."""
    level = acts.examples.defaultLogging(s, logLevel)()
    alg = acts.examples.TrackParamsEstimationAlgorithm(
        level=level,
        inputSeeds=seeds,
        outputTrackParameters=f"{prefix}estimatedparameters",
        outputSeeds=f"{prefix}estimatedseeds",
        trackingGeometry=setup.trackingGeometry,
        magneticField=setup.field,
        particleHypothesis=particleHypothesis or acts.ParticleHypothesis.muon,
        **PARAM_ESTIMATION,
    )
    s.addAlgorithm(alg)
    return alg.config.outputTrackParameters, alg.config.outputSeeds


def _performanceWriter(s, tracks, matching, reverse, label, logLevel):
    level = acts.examples.defaultLogging(s, logLevel)()
    cfg = acts.examples.PythonPatternRecognitionPerformanceWriter.Config()
    cfg.inputTracks = tracks
    cfg.inputParticles = "particles_selected"
    cfg.inputTrackParticleMatching = matching
    cfg.inputParticleTrackMatching = reverse
    cfg.inputParticleMeasurementsMap = "particle_measurements_map"
    cfg.label = label
    w = acts.examples.PythonPatternRecognitionPerformanceWriter(cfg, level)
    s.addWriter(w)
    return w


def addSeedPerformance(
    s: acts.examples.Sequencer, setup: DetectorSetup, prefix: str, logLevel=None
):
    """Seeds (those with estimated parameters) as tracks, truth-matched (ratio 1.0)."""
    level = acts.examples.defaultLogging(s, logLevel)()
    tracks = f"{prefix}seed-tracks"
    s.addAlgorithm(
        acts.examples.SeedsToTracks(
            level=level,
            inputSeeds=f"{prefix}estimatedseeds",
            inputTrackParameters=f"{prefix}estimatedparameters",
            outputTracks=tracks,
            trackingGeometry=setup.trackingGeometry,
        )
    )
    # a seed matches only when all of its points are one particle's (ACTS's seeding performance)
    return _matchedTrackWriter(s, tracks, f"{prefix}seed", "seed", logLevel, matchingRatio=1.0,
                               doubleMatching=False)


def addCkf(
    s: acts.examples.Sequencer,
    setup: DetectorSetup,
    prefix: str,
    ckf: CkfSetup | None = None,
    selection: TrackSelection | None = None,
    logLevel=None,
):
    """CKF on the branch's estimated parameters, truth matching and performance writer."""
    level = acts.examples.defaultLogging(s, logLevel)()
    ckf = ckf or CkfSetup()
    selection = selection or TrackSelection()
    vols = setup.volumes
    selector = acts.TrackSelector.Config(
        ptMin=selection.ptMin * u.GeV,
        absEtaMax=selection.absEtaMax,
        loc0Min=-selection.loc0Max * u.mm,
        loc0Max=selection.loc0Max * u.mm,
        minMeasurements=selection.minMeasurements,
        maxHoles=selection.maxHoles,
        maxOutliers=selection.maxOutliers,
    )
    finder = acts.examples.TrackFindingAlgorithm(
        level=level,
        measurementSelectorCfg=acts.MeasurementSelector.Config(
            [
                (
                    acts.GeometryIdentifier(),
                    (
                        [],
                        [ckf.chi2CutOffMeasurement],
                        [ckf.chi2CutOffOutlier],
                        [ckf.numMeasurementsCutOff],
                    ),
                )
            ]
        ),
        inputMeasurements="measurement_subset",
        inputInitialTrackParameters=f"{prefix}estimatedparameters",
        inputSeeds=f"{prefix}estimatedseeds",
        outputTracks=f"{prefix}ckf_tracks",
        findTracks=acts.examples.TrackFindingAlgorithm.makeTrackFinderFunction(
            setup.trackingGeometry, setup.field, level
        ),
        findTracksBrem=acts.examples.TrackFindingAlgorithm.makeBremTrackFinderFunction(
            setup.trackingGeometry, setup.field, level
        ),
        trackingGeometry=setup.trackingGeometry,
        magneticField=setup.field,
        trackSelectorCfg=selector,
        seedDeduplication=ckf.seedDeduplication,
        stayOnSeed=ckf.stayOnSeed,
        pixelVolumeIds=list(vols["pixel"]),
        stripVolumeIds=list(vols["short_strip"]) + list(vols["long_strip"]),
        maxPixelHoles=ckf.maxPixelHoles,
        maxStripHoles=ckf.maxStripHoles,
    )
    s.addAlgorithm(finder)
    return _matchedTrackWriter(s, finder.config.outputTracks, f"{prefix}ckf", "track", logLevel)


def _matchedTrackWriter(s, tracks: str, key: str, label: str, logLevel=None, matchingRatio=None,
                        doubleMatching=True):
    """Truth matching of tracks (by default > 50% of the hits and double matching, as
    ACTS's CKF performance) and their performance writer; the matchings are
    ``KEY_track_particle_matching`` and ``KEY_particle_track_matching``."""
    level = acts.examples.defaultLogging(s, logLevel)()
    s.addAlgorithm(
        acts.examples.TrackTruthMatcher(
            level=level,
            inputTracks=tracks,
            inputParticles="particles_selected",
            inputMeasurementParticlesMap="measurement_particles_map",
            outputTrackParticleMatching=f"{key}_track_particle_matching",
            outputParticleTrackMatching=f"{key}_particle_track_matching",
            doubleMatching=doubleMatching,
            **acts.examples.defaultKWArgs(matchingRatio=matchingRatio),
        )
    )
    return _performanceWriter(s, tracks, f"{key}_track_particle_matching", f"{key}_particle_track_matching",
                              label, logLevel)


def addAmbiguityResolution(
    s: acts.examples.Sequencer,
    prefix: str,
    config: AmbiguityResolutionConfig = ODD_AMBIGUITY,
    logLevel=None,
):
    """ACTS's greedy ambiguity resolution on the branch's CKF tracks (``PREFIXambi_tracks``),
    as ACTS's ODD chain runs it, with truth matching and a performance writer."""
    level = acts.examples.defaultLogging(s, logLevel)()
    alg = acts.examples.GreedyAmbiguityResolutionAlgorithm(
        level=level,
        inputTracks=f"{prefix}ckf_tracks",
        outputTracks=f"{prefix}ambi_tracks",
        **acts.examples.defaultKWArgs(
            maximumSharedHits=config.maximumSharedHits,
            nMeasurementsMin=config.nMeasurementsMin,
            maximumIterations=config.maximumIterations,
        ),
    )
    s.addAlgorithm(alg)
    return _matchedTrackWriter(s, alg.config.outputTracks, f"{prefix}ambi", "resolved", logLevel)


def addSeedingBranch(
    s: acts.examples.Sequencer,
    setup: DetectorSetup,
    seeder: str,
    spacePoints: str,
    houghConfig: HoughConfig | None = None,
    model=None,
    ckf: CkfSetup | None = None,
    selection: TrackSelection | None = None,
    ambiguity: AmbiguityResolutionConfig | None = ODD_AMBIGUITY,
    particleHypothesis=None,
    logLevel=None,
):
    """One seeding branch (``hough`` or ``triplet``): seeds, parameters, CKF, the
    greedy ambiguity resolution (None: none) and their writers.

    Returns a dict with the branch's prefix, writers and (hough) algorithm.
    """
    prefix = f"{seeder}_"
    out = {"prefix": prefix, "spacePoints": spacePoints}
    if seeder == "hough":
        alg = addHoughBranchSeeding(
            s, spacePoints, prefix, config=houghConfig, model=model, logLevel=logLevel
        )
        out["algorithm"] = alg
        seeds = alg.outputSeeds
    elif seeder == "triplet":
        seeds = addTripletSeeding(s, spacePoints, prefix, logLevel=logLevel)
    else:
        raise OptionError(f"unknown seeder {seeder!r}; use hough or triplet")
    out["seeds"] = seeds
    addParamsEstimation(s, setup, seeds, prefix, logLevel=logLevel, particleHypothesis=particleHypothesis)
    out["seedWriter"] = addSeedPerformance(s, setup, prefix, logLevel=logLevel)
    out["trackWriter"] = addCkf(s, setup, prefix, ckf, selection, logLevel=logLevel)
    if ambiguity is not None:
        out["resolvedWriter"] = addAmbiguityResolution(s, prefix, ambiguity, logLevel=logLevel)
    return out


def houghVolumes(setup: DetectorSetup, stereo: bool = False):
    """(volumes with one point per measurement, layers with stereo strip pairs).

    The Hough seeder uses every tracker layer. By default the long strips are
    digitized 2D (see ``digitization.smearing_entries``) and give one point per
    measurement; with ``stereo=True`` on the ODD (1D long strips) their space
    points are the stereo pairs of the double-sided modules, as in the paper.
    """
    v = setup.volumes
    if stereo and setup.profile == "odd":
        from acts_hough.detectors.odd.digitization import strip_layers

        return tuple(v["pixel"]) + tuple(v["short_strip"]), strip_layers()
    return tuple(v["pixel"]) + tuple(v["short_strip"]) + tuple(v["long_strip"]), ()


#: the usual pixel selection of the triplet seeder (ACTS's generic / ODD seeding
#: configs): the barrel and the four innermost disks of each pixel end-cap
TRIPLET_SELECTION = {
    "generic": tuple((8, l_) for l_ in (2, 4, 6, 8))
    + tuple((9, l_) for l_ in (2, 4, 6, 8))
    + tuple((7, l_) for l_ in (8, 10, 12, 14)),
    "odd": tuple((17, l_) for l_ in (2, 4, 6, 8))
    + tuple((18, l_) for l_ in (2, 4, 6, 8))
    + tuple((16, l_) for l_ in (10, 12, 14, 16)),
}


def tripletVolumes(setup: DetectorSetup):
    """The usual pixel selection of the triplet seeder, as (volume, layer) pairs."""
    return TRIPLET_SELECTION[setup.profile]


def writeGeometrySelection(path, selection) -> Path:
    """A JSON geometry selection (as ``addSeeding``'s ``geoSelectionConfigFile`` reads)."""
    import json

    entries = []
    for g in geometrySelection(selection):
        e = {"volume": g.volume}
        if g.layer:
            e["layer"] = g.layer
        entries.append(e)
    return write_text(path, json.dumps(entries, indent=1))


def defaultCacheDir(outputDir) -> Path:
    return Path(outputDir) / "generated"
