"""A Fatras muon gun on the ODD replica that writes its hits (and particles) as CSV:
the sequence behind ``scripts/validate_odd.py`` and the geometry tests."""

from __future__ import annotations

import math

import acts
import acts.examples


def muon_gun_sequence(odd, output_dir, *, events=1, muons=1, pt_gev=(10.0, 10.0),
                      eta=(0.0, 1e-6), phi=(0.0, 2 * math.pi), randomize_charge=True,
                      vertex_sigma_mm=None, interactions=True, seed=1, threads=1,
                      write_particles=False):
    """A Sequencer: muon gun -> Fatras on ``odd`` (an ``acts_hough.detectors.odd.build_odd``
    result) -> ``event*-hits.csv`` (and ``-particles.csv``) in ``output_dir``.

    ``eta`` is drawn uniformly, ``phi`` in radians; ``vertex_sigma_mm`` = (sigma_xy,
    sigma_z) of a Gaussian vertex, None for the origin. The caller runs it.
    """
    from acts.examples.simulation import (
        EtaConfig,
        MomentumConfig,
        ParticleConfig,
        PhiConfig,
        addFatras,
        addParticleGun,
    )

    u = acts.UnitConstants
    quiet = acts.logging.WARNING
    s = acts.examples.Sequencer(events=events, numThreads=threads, outputDir=str(output_dir),
                                logLevel=quiet)
    rnd = acts.examples.RandomNumbers(seed=seed)
    if vertex_sigma_mm is None:
        vertex = acts.examples.FixedVertexGenerator(fixed=acts.Vector4(0, 0, 0, 0))
    else:
        sxy, sz = vertex_sigma_mm
        vertex = acts.examples.GaussianVertexGenerator(
            mean=acts.Vector4(0, 0, 0, 0), stddev=acts.Vector4(sxy * u.mm, sxy * u.mm, sz * u.mm, 0.0))
    addParticleGun(
        s,
        MomentumConfig(pt_gev[0] * u.GeV, pt_gev[1] * u.GeV, transverse=True),
        EtaConfig(eta[0], eta[1], uniform=True),
        PhiConfig(phi[0], phi[1]),
        ParticleConfig(muons, acts.PdgParticle.eMuon, randomizeCharge=randomize_charge),
        vtxGen=vertex,
        rnd=rnd,
        logLevel=quiet,
    )
    addFatras(s, odd.trackingGeometry, odd.field, rnd=rnd, enableInteractions=interactions,
              inputParticles="particles_generated", logLevel=quiet)
    s.addWriter(acts.examples.CsvSimHitWriter(level=quiet, inputSimHits="simhits",
                                              outputDir=str(output_dir), outputStem="hits"))
    if write_particles:
        s.addWriter(acts.examples.CsvParticleWriter(level=quiet, inputParticles="particles_generated",
                                                    outputDir=str(output_dir), outputStem="particles"))
    return s
