"""Truth matching and ACTS's performance writers of the seeds and tracks of a branch.

The writers (``PythonPatternRecognitionPerformanceWriter``) are what these helpers
return: their ``stats()`` and ``histograms()`` make the summary and performance.root.
"""

from __future__ import annotations

import acts
import acts.examples


def addTruthMatching(
    s: acts.examples.Sequencer,
    tracks: str,
    key: str,
    matchingRatio: float | None = None,
    doubleMatching: bool | None = None,
    logLevel=None,
) -> tuple[str, str]:
    """Truth matching of ``tracks`` (None: ACTS's default, more than half of the hits
    and double matching); returns ``KEY_track_particle_matching`` and
    ``KEY_particle_track_matching``."""
    alg = acts.examples.TrackTruthMatcher(
        level=acts.examples.defaultLogging(s, logLevel)(),
        inputTracks=tracks,
        inputParticles="particles_selected",
        inputMeasurementParticlesMap="measurement_particles_map",
        outputTrackParticleMatching=f"{key}_track_particle_matching",
        outputParticleTrackMatching=f"{key}_particle_track_matching",
        **acts.examples.defaultKWArgs(matchingRatio=matchingRatio, doubleMatching=doubleMatching),
    )
    s.addAlgorithm(alg)
    return alg.config.outputTrackParticleMatching, alg.config.outputParticleTrackMatching


def addPerformanceWriter(s: acts.examples.Sequencer, tracks: str, matching: tuple[str, str], label: str,
                         logLevel=None):
    """ACTS's pattern-recognition performance of ``tracks`` against the selected
    particles, with the ``matching`` keys of :func:`addTruthMatching`; returns the writer."""
    cfg = acts.examples.PythonPatternRecognitionPerformanceWriter.Config()
    cfg.inputTracks = tracks
    cfg.inputParticles = "particles_selected"
    cfg.inputTrackParticleMatching, cfg.inputParticleTrackMatching = matching
    cfg.inputParticleMeasurementsMap = "particle_measurements_map"
    cfg.label = label
    w = acts.examples.PythonPatternRecognitionPerformanceWriter(cfg, acts.examples.defaultLogging(s, logLevel)())
    s.addWriter(w)
    return w


def addTrackPerformance(s: acts.examples.Sequencer, tracks: str, key: str, label: str,
                        logLevel=None, **matching):
    """Truth matching (``matching``: of :func:`addTruthMatching`) and the performance writer."""
    keys = addTruthMatching(s, tracks, key, logLevel=logLevel, **matching)
    return addPerformanceWriter(s, tracks, keys, label, logLevel=logLevel)


def addSeedPerformance(s: acts.examples.Sequencer, setup, prefix: str, logLevel=None):
    """The seeds with estimated parameters as tracks (``PREFIXseed-tracks``), matched
    as ACTS's seeding performance (all points one particle's), and their writer."""
    tracks = f"{prefix}seed-tracks"
    s.addAlgorithm(
        acts.examples.SeedsToTracks(
            level=acts.examples.defaultLogging(s, logLevel)(),
            inputSeeds=f"{prefix}estimatedseeds",
            inputTrackParameters=f"{prefix}estimatedparameters",
            outputTracks=tracks,
            trackingGeometry=setup.trackingGeometry,
        )
    )
    return addTrackPerformance(s, tracks, f"{prefix}seed", "seed", logLevel,
                               matchingRatio=1.0, doubleMatching=False)
