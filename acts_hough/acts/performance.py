"""Truth matching and ACTS's performance writers of the seeds and tracks of a branch.

The writers (``PythonPatternRecognitionPerformanceWriter``) are what these helpers
return: their ``stats()`` and ``histograms()`` make the summary and performance.root.
"""

from __future__ import annotations

import acts
import acts.examples

#: the selected particles of the generation's first vertex (the hard scatter: the gun
#: or the ttbar event under pile-up)
HARD_SCATTER_PARTICLES = "particles_hs_selected"


def addHardScatterSelection(s: acts.examples.Sequencer, logLevel=None) -> str:
    """The selected particles of the hard-scatter vertex (primary vertex id 1)."""
    alg = acts.examples.ParticleSelector(
        level=acts.examples.defaultLogging(s, logLevel)(),
        inputParticles="particles_selected",
        outputParticles=HARD_SCATTER_PARTICLES,
        minPrimaryVertexId=1,
        maxPrimaryVertexId=2,  # ACTS's ranges are [min, max)
    )
    s.addAlgorithm(alg)
    return alg.config.outputParticles


def addTruthMatching(
    s: acts.examples.Sequencer,
    tracks: str,
    key: str,
    matchingRatio: float | None = None,
    doubleMatching: bool | None = None,
    logLevel=None,
    particles: str = "particles_selected",
) -> tuple[str, str]:
    """Truth matching of ``tracks`` to ``particles`` (None: ACTS's default, more than
    half of the hits and double matching); returns ``KEY_track_particle_matching`` and
    ``KEY_particle_track_matching``."""
    alg = acts.examples.TrackTruthMatcher(
        level=acts.examples.defaultLogging(s, logLevel)(),
        inputTracks=tracks,
        inputParticles=particles,
        inputMeasurementParticlesMap="measurement_particles_map",
        outputTrackParticleMatching=f"{key}_track_particle_matching",
        outputParticleTrackMatching=f"{key}_particle_track_matching",
        **acts.examples.defaultKWArgs(matchingRatio=matchingRatio, doubleMatching=doubleMatching),
    )
    s.addAlgorithm(alg)
    return alg.config.outputTrackParticleMatching, alg.config.outputParticleTrackMatching


def addPerformanceWriter(s: acts.examples.Sequencer, tracks: str, matching: tuple[str, str], label: str,
                         logLevel=None, particles: str = "particles_selected"):
    """ACTS's pattern-recognition performance of ``tracks`` against ``particles``, with
    the ``matching`` keys of :func:`addTruthMatching`; returns the writer."""
    cfg = acts.examples.PythonPatternRecognitionPerformanceWriter.Config()
    cfg.inputTracks = tracks
    cfg.inputParticles = particles
    cfg.inputTrackParticleMatching, cfg.inputParticleTrackMatching = matching
    cfg.inputParticleMeasurementsMap = "particle_measurements_map"
    cfg.label = label
    w = acts.examples.PythonPatternRecognitionPerformanceWriter(cfg, acts.examples.defaultLogging(s, logLevel)())
    s.addWriter(w)
    return w


def addTrackPerformance(s: acts.examples.Sequencer, tracks: str, key: str, label: str,
                        logLevel=None, particles: str = "particles_selected", **matching):
    """Truth matching (``matching``: of :func:`addTruthMatching`) and the performance writer."""
    keys = addTruthMatching(s, tracks, key, logLevel=logLevel, particles=particles, **matching)
    return addPerformanceWriter(s, tracks, keys, label, logLevel=logLevel, particles=particles)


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
