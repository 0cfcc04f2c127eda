"""The Hough seeder in the ACTS examples framework (PyPI ``pyacts``, import ``acts``).

- ``algorithm``: ``HoughSeedingAlgorithm`` (an ``acts.examples.IAlgorithm``: whiteboard
  ``acts.SpacePointContainer`` in, ``acts.SeedContainer`` on that container out).
- ``record``: ``HoughRunRecord``, what the seeding algorithm and the ``EventCollector``
  hand on (created by the caller, given to both).
- ``convert``: fast container -> numpy conversion (layer keys by bisection).
- ``detector``: the detector of a chain by name (the ``setup`` modules of
  :mod:`acts_hough.detectors`).
- The chain's stages, ``addX(s, ...)`` returning whiteboard keys, as
  ``acts.examples.reconstruction``: ``generation`` (Pythia8 ttbar / SoftQCD and a
  particle gun as cached HepMC3), ``simulation`` (their reading, Fatras),
  ``digitization`` (smearing, space points), ``seeding`` (``addHoughSeeding``, also the
  ``customSeeder`` of ``addSeeding(seedingAlgorithm=SeedingAlgorithm.PythonCallable)``,
  the triplet seeder, parameter estimation), ``performance`` (truth matching,
  writers), ``tracking`` (CKF, ambiguity resolution), ``chain`` (a branch, the chain).
- ``collect`` / ``summary`` / ``outputs`` / ``fullchain``: truth and peak metrics,
  summary.json, ROOT histograms, Parquet dataset and the CLI of
  ``scripts/full_chain_odd.py``.
"""

from acts_hough.acts.algorithm import HoughSeedingAlgorithm
from acts_hough.acts.record import HoughRunRecord
from acts_hough.acts.seeding import addHoughSeeding

__all__ = ["HoughRunRecord", "HoughSeedingAlgorithm", "addHoughSeeding"]
