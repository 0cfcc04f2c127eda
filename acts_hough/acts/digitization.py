"""Digitization and space points of the chains.

``addDigitization``: ACTS's smearing digitization with the detector's configuration
(written beside the outputs; the resolutions are those of
:mod:`acts_hough.detectors.odd.digitization`) and the reconstructable-particle
selection (``particles_selected``). ``addSpacePoints``: ACTS's ``SpacePointMaker`` on
a geometry selection.
"""

from __future__ import annotations

import json
from pathlib import Path

import acts
import acts.examples
from acts.examples.simulation import ParticleSelectorConfig, addDigiParticleSelection
from acts.examples.simulation import addDigitization as addActsDigitization

from acts_hough.atomic import write_text

u = acts.UnitConstants

#: the file of the digitization configuration in the output folder
DIGI_CONFIG_FILE = "digi-smearing-config.json"


def addDigitization(
    s: acts.examples.Sequencer,
    setup,
    rnd: acts.examples.RandomNumbers,
    outputDir,
    logLevel=None,
) -> str:
    """Smearing digitization of ``setup`` (an ``acts_hough.acts.detector.DetectorSetup``;
    its configuration goes to ``OUTPUTDIR/digi-smearing-config.json``) and the
    selection of the reconstructable particles, as ACTS's ODD chain (pT > 1 GeV,
    |eta| < 3, >= 9 measurements, charged).

    Returns the key of the measurements the reconstruction reads.
    """
    digiConfigFile = write_text(Path(outputDir) / DIGI_CONFIG_FILE, json.dumps(setup.digiConfig, indent=1))
    addActsDigitization(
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
    return "measurement_subset"


def geometry_selection(selection):
    """GeometryIdentifiers of ``selection`` (volume ids or (volume, layer) pairs), sorted."""
    keys = sorted(
        {(int(v), 0) if not isinstance(v, (tuple, list)) else (int(v[0]), int(v[1])) for v in selection}
    )
    return [acts.GeometryIdentifier(volume=v, layer=l_) for v, l_ in keys]


def addSpacePoints(
    s: acts.examples.Sequencer,
    setup,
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
    alg = acts.examples.SpacePointMaker(
        level=level,
        inputMeasurements="measurement_subset",
        outputSpacePoints=outputSpacePoints,
        trackingGeometry=setup.trackingGeometry,
        geometrySelection=geometry_selection(volumes),
        stripGeometrySelection=geometry_selection(stripVolumes) if stripVolumes else [],
    )
    s.addAlgorithm(alg)
    return alg.config.outputSpacePoints


def write_geometry_selection(path, selection) -> Path:
    """A JSON geometry selection (as ``addSeeding``'s ``geoSelectionConfigFile`` reads)."""
    entries = []
    for g in geometry_selection(selection):
        e = {"volume": g.volume}
        if g.layer:
            e["layer"] = g.layer
        entries.append(e)
    return write_text(path, json.dumps(entries, indent=1))
