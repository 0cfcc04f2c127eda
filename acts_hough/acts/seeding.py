"""Seeding of the chains, in the style of ``acts.examples.reconstruction``: the Hough
seeder, ACTS's GridTriplet seeder and the track parameters of the seeds.

Every whiteboard key of a seeding branch carries its prefix (``hough_``,
``triplet_``: :class:`Seeder`), so that both run on the same events in one Sequencer.
"""

from __future__ import annotations

from enum import Enum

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
    def algorithm_name(self) -> str:
        """The seeding algorithm's name (as timing.csv gives it)."""
        return {Seeder.Hough: "HoughSeedingAlgorithm", Seeder.Triplet: "GridTripletSeedingAlgorithm"}[self]


def addHoughSeeding(
    s: acts.examples.Sequencer,
    spacePoints: str = "spacepoints",
    outputSeeds: str = "seeds",
    config: HoughConfig | None = None,
    record: HoughRunRecord | None = None,
    logLevel: acts.logging.Level | None = None,
    trackingGeometry=None,
    name: str = "HoughSeedingAlgorithm",
) -> str:
    """Add the Hough seeder to ``s``; returns the output seeds key.

    ``config``: the seeder's HoughConfig, its classifier's model included (None: the
    default one, the ODD's; the commands build it with
    :func:`acts_hough.seeder_config.build_config`); ``record`` gets every event's
    figures (see :class:`~acts_hough.acts.record.HoughRunRecord`).

    Also the ``customSeeder`` of ``acts.examples.reconstruction.addSeeding`` with
    ``seedingAlgorithm=SeedingAlgorithm.PythonCallable``: ``customSeederConfig`` is the
    HoughConfig (``functools.partial`` gives a record), and the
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
        level=acts.examples.defaultLogging(s, logLevel)(),
        record=record,
        name=name,
    )
    s.addAlgorithm(alg)
    return alg.outputSeeds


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


def addTripletSeeding(
    s: acts.examples.Sequencer, setup, spacePoints: str, prefix: str = "triplet_", logLevel=None,
    config: str = "default",
) -> str:
    """ACTS's GridTriplet seeding in the detector's field, with the seed-finder settings
    ``config`` names in TRIPLET_CONFIGS ("default": ACTS's defaults, as ACTS's
    full_chain_odd.py)."""
    if config not in TRIPLET_CONFIGS:
        raise ValueError(f"unknown triplet configuration {config!r}; use one of {', '.join(TRIPLET_CONFIGS)}")
    alg = acts.examples.GridTripletSeedingAlgorithm(
        level=acts.examples.defaultLogging(s, logLevel)(),
        inputSpacePoints=spacePoints,
        outputSeeds=f"{prefix}seeds",
        bFieldInZ=setup.bfieldT * u.T,
        **TRIPLET_CONFIGS[config],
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
