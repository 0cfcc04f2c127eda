"""Seeding of the chains, in the style of ``acts.examples.reconstruction``: the Hough
seeder, ACTS's GridTriplet seeder and the track parameters of the seeds.

Every whiteboard key of a seeding branch carries its prefix (``hough_``,
``triplet_``: :class:`Seeder`), so that both run on the same events in one Sequencer.
"""

from __future__ import annotations

from enum import Enum
from pathlib import Path

import acts
import acts.examples

from acts_hough import HoughConfig
from acts_hough.acts.algorithm import HoughSeedingAlgorithm
from acts_hough.acts.record import HoughRunRecord

u = acts.UnitConstants


class Seeder(Enum):
    """The seeder of a branch; its value names the branch and prefixes its keys."""

    Hough = "hough"
    Triplet = "triplet"

    @property
    def prefix(self) -> str:
        return f"{self.value}_"

    @property
    def algorithmName(self) -> str:
        """The seeding algorithm's name (as timing.csv gives it)."""
        return {Seeder.Hough: "HoughSeedingAlgorithm", Seeder.Triplet: "GridTripletSeedingAlgorithm"}[self]


def addHoughSeeding(
    s: acts.examples.Sequencer,
    spacePoints: str = "spacepoints",
    outputSeeds: str = "seeds",
    config: HoughConfig | None = None,
    model: str | Path | None = None,
    record: HoughRunRecord | None = None,
    logLevel: acts.logging.Level | None = None,
    trackingGeometry=None,
    name: str = "HoughSeedingAlgorithm",
) -> str:
    """Add the Hough seeder to ``s``; returns the output seeds key.

    ``config``: the seeder's HoughConfig (None: the default one, the ODD's);
    ``model`` overrides its classifier's model (None keeps the config's, "none"
    switches it off); ``record`` gets every event's figures (see
    :class:`~acts_hough.acts.record.HoughRunRecord`).

    Also the ``customSeeder`` of ``acts.examples.reconstruction.addSeeding`` with
    ``seedingAlgorithm=SeedingAlgorithm.PythonCallable``: ``customSeederConfig`` is the
    HoughConfig (``functools.partial`` gives the model or a record), and the
    ``trackingGeometry`` addSeeding passes is not used.
    """
    if isinstance(config, dict) and not config:  # addSeeding without customSeederConfig
        config = None
    if config is not None and not isinstance(config, HoughConfig):
        raise TypeError(f"addHoughSeeding: config must be a HoughConfig, got {config!r}")
    alg = HoughSeedingAlgorithm(
        inputSpacePoints=spacePoints,
        outputSeeds=outputSeeds,
        config=config,
        model=model,
        level=acts.examples.defaultLogging(s, logLevel)(),
        record=record,
        name=name,
    )
    s.addAlgorithm(alg)
    return alg.outputSeeds


def addTripletSeeding(
    s: acts.examples.Sequencer, setup, spacePoints: str, prefix: str = "triplet_", logLevel=None
) -> str:
    """ACTS's GridTriplet seeding with its default configuration (as ACTS's
    full_chain_odd.py) in the detector's field."""
    alg = acts.examples.GridTripletSeedingAlgorithm(
        level=acts.examples.defaultLogging(s, logLevel)(),
        inputSpacePoints=spacePoints,
        outputSeeds=f"{prefix}seeds",
        bFieldInZ=setup.bfieldT * u.T,
    )
    s.addAlgorithm(alg)
    return alg.config.outputSeeds


def addParamsEstimation(
    s: acts.examples.Sequencer,
    setup,
    seeds: str,
    prefix: str,
    particleHypothesis: acts.ParticleHypothesis | None = None,
    initialSigmas: list | None = None,
    initialSigmaQoverPt: float | None = None,
    initialSigmaPtRel: float | None = None,
    initialVarInflation: list | None = None,
    logLevel=None,
) -> tuple[str, str]:
    """Track parameters of the seeds (``PREFIXestimatedparameters``, and the seeds that
    have them, ``PREFIXestimatedseeds``), as ACTS's full_chain_odd.py estimates them:
    the muon hypothesis unless one is given (the CKF's brem-aware finder follows an
    electron's), the initial covariance ACTS's (None: its default)."""
    alg = acts.examples.TrackParamsEstimationAlgorithm(
        level=acts.examples.defaultLogging(s, logLevel)(),
        inputSeeds=seeds,
        outputTrackParameters=f"{prefix}estimatedparameters",
        outputSeeds=f"{prefix}estimatedseeds",
        trackingGeometry=setup.trackingGeometry,
        magneticField=setup.field,
        particleHypothesis=particleHypothesis or acts.ParticleHypothesis.muon,
        **acts.examples.defaultKWArgs(
            initialSigmas=initialSigmas,
            initialSigmaQoverPt=initialSigmaQoverPt,
            initialSigmaPtRel=initialSigmaPtRel,
            initialVarInflation=initialVarInflation,
        ),
    )
    s.addAlgorithm(alg)
    return alg.config.outputTrackParameters, alg.config.outputSeeds
