"""Generation and simulation of the chains, in the style of ``acts.examples.simulation``.

``addGeneration``: the HepMC3 files of :mod:`acts_hough.acts.generation` (hard
scatter and pile-up, generated or cached) read back with the beam spot.
``addSimulation``: generator-level selection and Fatras with interactions.
"""

from __future__ import annotations

from collections import namedtuple

import acts
import acts.examples
from acts.examples.simulation import ParticleSelectorConfig, addFatras, addGenParticleSelection

from acts_hough.acts import generation

u = acts.UnitConstants

GenerationConfig = namedtuple(
    "GenerationConfig",
    [
        "ttbar",  # bool: Pythia8 ttbar hard scatter, else the particle gun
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

#: what addGeneration made: whiteboard keys, a label of the sample, the HepMC3 files used
Generated = namedtuple("Generated", ["particles", "vertices", "label", "files"])


def particle_hypothesis_name(species, pileup: float = 0.0) -> str:
    """The hypothesis of every seed's track parameters: "electron" for an electron gun
    without pile-up (so that the CKF's brem-aware finder runs), else "muon", as ACTS's
    ODD chain. Under pile-up the electron hypothesis would send every pile-up pion's
    seed through the brem-aware finder: tracks with non-positive covariances, and
    floating-point exceptions in the CKF and the vertex finder that stopped the chain
    (issue 25); the seeds carry no particle identity to pick the electrons' out."""
    electrons = bool(species) and all(sp.startswith("e") for sp in species)
    return "electron" if electrons and pileup <= 0 else "muon"



def generation_inputs(cacheDir, nEvents: int, cfg: GenerationConfig):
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
) -> Generated:
    """HepMC3Reader (hard scatter + pile-up, beam spot) and the HepMC3 -> particle converter."""
    import acts.examples.hepmc3 as hepmc3

    level = acts.examples.defaultLogging(s, logLevel)()
    cfg = cfg or GenerationConfig()
    inputs, files, label = generation_inputs(cacheDir, nEvents, cfg)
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
    return Generated(conv.config.outputParticles, conv.config.outputVertices, label, files)


def addSimulation(s: acts.examples.Sequencer, setup, rnd: acts.examples.RandomNumbers, logLevel=None):
    """Generator-level selection (as ACTS's ODD chain) and Fatras with interactions on
    ``setup`` (an ``acts_hough.acts.detector.DetectorSetup``).

    Returns the keys of the simulated particles and hits.
    """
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
    return "particles_simulated", "simhits"
