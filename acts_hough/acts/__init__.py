"""The Hough seeder in the ACTS examples framework (PyPI ``pyacts``, import ``acts``).

- ``algorithm``: ``HoughSeedingAlgorithm`` (an ``acts.examples.IAlgorithm``: whiteboard
  ``acts.SpacePointContainer`` in, ``acts.SeedContainer`` on that container out) and
  ``addHoughSeeding``, also usable as ``customSeeder`` of
  ``acts.examples.reconstruction.addSeeding(seedingAlgorithm=SeedingAlgorithm.PythonCallable)``.
- ``convert``: fast container -> numpy conversion (layer keys by bisection).
- ``generation``: Pythia8 (pythia8mc) ttbar / SoftQCD and a muon gun as cached HepMC3.
- ``digitization``: the project's smearing configuration from the ODD resolutions.
- ``chain``: ``addSomething(s, ...)`` helpers for the full chains (both seeders).
- ``collect`` / ``outputs`` / ``fullchain``: truth, peak metrics, summary.json, ROOT
  histograms, Parquet dataset and the CLI of ``scripts/full_chain_odd.py``.
"""

from acts_hough.acts.algorithm import HoughSeedingAlgorithm, addHoughSeeding, lastHoughAlgorithm

__all__ = ["HoughSeedingAlgorithm", "addHoughSeeding", "lastHoughAlgorithm"]
