"""Seeding of the chains, in the style of ``acts.examples.reconstruction``: the Hough
seeder, ACTS's GridTriplet seeder and the track parameters of the seeds.

Every whiteboard key of a seeding branch carries its prefix (``hough_``,
``triplet_``: :class:`Seeder`), so that both run on the same events in one Sequencer.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

import acts
import acts.examples

from acts_hough import HoughConfig
from acts_hough.acts.algorithm import HoughSeedingAlgorithm
from acts_hough.acts.record import HoughRunRecord
from acts_hough.acts.stock_seeders import TRIPLET_CONFIGS, addTripletSeeding  # noqa: F401 (their home before)
from acts_hough.timing import SEEDING_ALGORITHMS, seeder_names


class Seeder(Enum):
    """The seeder of a branch (``--seeding``'s names)."""

    Hough = "hough"
    Triplet = "triplet"
    Orthogonal = "orthogonal"
    AdaptiveHough = "adaptive-hough"
    Truth = "truth"

    @property
    def prefix(self) -> str:
        return f"{self.value.replace('-', '_')}_"

    @property
    def algorithm_name(self) -> str:
        """The seeding algorithm's name (as timing.csv gives it)."""
        return SEEDING_ALGORITHMS[self.value]

    @property
    def takes_triplet_config(self) -> bool:
        return self in (Seeder.Triplet, Seeder.Orthogonal)


@dataclass(frozen=True)
class BranchSpec:
    """One seeding branch of a chain: its name (the summary's key; its whiteboard keys
    carry it as a prefix), its seeder and, for the triplet seeders, the settings' name."""

    name: str
    seeder: Seeder
    triplet_config: str | None = None

    @property
    def prefix(self) -> str:
        return f"{self.name.replace('-', '_')}_"


def branch_specs(seeders, triplet_configs=("default",)) -> tuple[BranchSpec, ...]:
    """The branches of ``seeders`` (names, in order; "both": hough and triplet): a
    triplet seeder runs once per configuration, as ``triplet`` for one and
    ``triplet_NAME`` for several."""
    out = []
    for name in seeder_names(seeders):
        seeder = Seeder(name)
        if not seeder.takes_triplet_config:
            out.append(BranchSpec(name, seeder))
        elif len(triplet_configs) == 1:
            out.append(BranchSpec(name, seeder, triplet_configs[0]))
        else:
            out += [BranchSpec(f"{name}_{c}", seeder, c) for c in dict.fromkeys(triplet_configs)]
    return tuple(out)


def addHoughSeeding(
    s: acts.examples.Sequencer,
    spacePoints: str = "spacepoints",
    outputSeeds: str = "seeds",
    config: HoughConfig | None = None,
    record: HoughRunRecord | None = None,
    logLevel: acts.logging.Level | None = None,
    trackingGeometry=None,
    field=None,
    forceModel: bool = False,
    name: str = "HoughSeedingAlgorithm",
) -> str:
    """Add the Hough seeder to ``s``; returns the output seeds key.

    ``config``: the seeder's HoughConfig, its classifier's model included (None: the
    default one; the commands build it with :func:`acts_hough.seeder_config.build_config`);
    ``record`` gets every event's figures (see :class:`~acts_hough.acts.record.HoughRunRecord`).

    ``trackingGeometry``: the seeder learns its detector from it
    (acts_hough.acts.geometry.profile_for_geometry): the config's profile where the
    geometry has its layers, else the profile derived from the geometry. ``field``: an
    ``acts.MagneticFieldProvider`` or tesla; without a config the seeder takes its z
    component at the origin, and a config whose field differs by more than 1% is
    refused. The network runs only on the detector and field its card was trained on
    (``forceModel``: anyway, with a warning).

    Also the ``customSeeder`` of ``acts.examples.reconstruction.addSeeding`` with
    ``seedingAlgorithm=SeedingAlgorithm.PythonCallable`` (``customSeederConfig``: the
    HoughConfig; ``functools.partial`` gives the field or a record).
    """
    if isinstance(config, dict) and not config:  # addSeeding without customSeederConfig
        config = None
    if config is not None and not isinstance(config, HoughConfig):
        raise TypeError(f"addHoughSeeding: config must be a HoughConfig, got {config!r}")
    level = acts.examples.defaultLogging(s, logLevel)()
    config = _config_for(config, trackingGeometry, field, forceModel, acts.getDefaultLogger("addHoughSeeding", level))
    alg = HoughSeedingAlgorithm(
        inputSpacePoints=spacePoints,
        outputSeeds=outputSeeds,
        config=config,
        level=level,
        record=record,
        name=name,
    )
    s.addAlgorithm(alg)
    return alg.outputSeeds


def _config_for(config, trackingGeometry, field, force_model: bool, logger) -> HoughConfig:
    """The seeder's config on this geometry and in this field."""
    from dataclasses import replace

    from acts_hough.acts.geometry import field_tesla, profile_for_geometry
    from acts_hough.hough.provenance import FIELD_TOLERANCE

    given = config is not None
    config = config if given else HoughConfig()
    if trackingGeometry is not None:
        profile = profile_for_geometry(config.profile, trackingGeometry, logger)
        if profile is not config.profile:
            config = replace(config, detector=profile.name if profile.name != "derived" else profile)
    if field is not None:
        bz = field_tesla(field)
        if not given:
            config = config.with_field(bz)
        elif abs(config.accumulator.bfield_tesla - bz) > FIELD_TOLERANCE * abs(bz):
            raise ValueError(f"addHoughSeeding: the seeder's field ({config.accumulator.bfield_tesla:g} T, "
                             f"accumulator.bfield_tesla) is not the chain's ({bz:g} T at the origin): "
                             "set it with HoughConfig.with_field or leave the config out")
    if force_model:
        config = replace(config, classifier=replace(config.classifier, force=True))
    return config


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
    spacePointSelection=None,
    logLevel=None,
) -> tuple[str, str]:
    """Track parameters of the seeds (``PREFIXestimatedparameters``, and the seeds that
    have them, ``PREFIXestimatedseeds``), as ACTS's full_chain_odd.py estimates them:
    the muon hypothesis unless one is given (the CKF's brem-aware finder follows an
    electron's), the initial covariance ACTS's (None: its default); ``spacePointSelection``
    (an ``acts.examples.SeedSpacePointSelection``; None: ACTS's, the first three points)."""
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
            spacePointSelection=spacePointSelection,
        ),
    )
    s.addAlgorithm(alg)
    return alg.config.outputTrackParameters, alg.config.outputSeeds
