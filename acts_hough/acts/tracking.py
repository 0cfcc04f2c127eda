"""Track finding of the chains: ACTS's CKF and greedy ambiguity resolution on a
branch's estimated parameters, configured with ACTS's own config tuples
(``acts.examples.reconstruction.CkfConfig``, ``TrackSelectorConfig``,
``AmbiguityResolutionConfig``; None fields: ACTS's defaults).
"""

from __future__ import annotations

import acts
import acts.examples
from acts.examples.reconstruction import (
    AmbiguityResolutionConfig,
    CkfConfig,
    TrackSelectorConfig,
    trackSelectorDefaultKWArgs,
)

u = acts.UnitConstants

#: the tracks the CKF keeps (ACTS's ODD chain's, with pT > 1 GeV for every sample)
TRACK_SELECTION = TrackSelectorConfig(
    pt=(1.0 * u.GeV, None),
    absEta=(None, 3.0),
    loc0=(-4.0 * u.mm, 4.0 * u.mm),
    nMeasurementsMin=7,
    maxHoles=2,
    maxOutliers=2,
)

#: the greedy ambiguity resolution of ACTS's full_chain_odd.py
ODD_AMBIGUITY = AmbiguityResolutionConfig(maximumSharedHits=3, maximumIterations=1000000, nMeasurementsMin=7)


def ckf_config(setup) -> CkfConfig:
    """The CKF of ACTS's ODD chain (seed deduplication, stay on seed, at most 1 pixel
    and 2 strip holes; ACTS's chi2 cuts) on the detector's pixel and strip volumes."""
    v = setup.volumes
    return CkfConfig(
        seedDeduplication=True,
        stayOnSeed=True,
        pixelVolumes=list(v["pixel"]),
        stripVolumes=list(v["short_strip"]) + list(v["long_strip"]),
        maxPixelHoles=1,
        maxStripHoles=2,
    )


def addCkf(
    s: acts.examples.Sequencer,
    setup,
    prefix: str,
    ckf: CkfConfig | None = None,
    selection: TrackSelectorConfig | None = TRACK_SELECTION,
    logLevel=None,
) -> str:
    """CKF (``PREFIXckf_tracks``) from the branch's estimated parameters and seeds.

    ``ckf``: None is :func:`ckf_config`; ``selection``: None keeps every track.
    """
    level = acts.examples.defaultLogging(s, logLevel)()
    ckf = ckf or ckf_config(setup)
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
        **acts.examples.defaultKWArgs(
            trackSelectorCfg=None if selection is None
            else acts.TrackSelector.Config(**trackSelectorDefaultKWArgs(selection)),
            maxSteps=ckf.maxSteps,
            seedDeduplication=ckf.seedDeduplication,
            stayOnSeed=ckf.stayOnSeed,
            pixelVolumeIds=ckf.pixelVolumes,
            stripVolumeIds=ckf.stripVolumes,
            maxPixelHoles=ckf.maxPixelHoles,
            maxStripHoles=ckf.maxStripHoles,
            trimTracks=ckf.trimTracks,
            recordMaterialStates=ckf.recordMaterialStates,
            useJosephFormulation=ckf.useJosephFormulation,
            constrainToVolumeIds=ckf.constrainToVolumes,
            endOfWorldVolumeIds=ckf.endOfWorldVolumes,
        ),
    )
    s.addAlgorithm(finder)
    return finder.config.outputTracks


def addAmbiguityResolution(
    s: acts.examples.Sequencer,
    prefix: str,
    config: AmbiguityResolutionConfig = ODD_AMBIGUITY,
    logLevel=None,
) -> str:
    """ACTS's greedy ambiguity resolution on the branch's CKF tracks (``PREFIXambi_tracks``)."""
    alg = acts.examples.GreedyAmbiguityResolutionAlgorithm(
        level=acts.examples.defaultLogging(s, logLevel)(),
        inputTracks=f"{prefix}ckf_tracks",
        outputTracks=f"{prefix}ambi_tracks",
        **acts.examples.defaultKWArgs(
            maximumSharedHits=config.maximumSharedHits,
            nMeasurementsMin=config.nMeasurementsMin,
            maximumIterations=config.maximumIterations,
        ),
    )
    s.addAlgorithm(alg)
    return alg.config.outputTracks
