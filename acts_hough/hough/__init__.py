"""The engine: Hough-transform seeding over numpy arrays, with no detector, no dataset
and no acts in it. One module per stage, in the order they run (``seeder.py`` wires
them):

``slicing`` -> ``fill`` (on the ``plane``) -> ``plateaux`` -> ``rzcheck`` -> ``ridges``
-> ``seeds`` (its kernels in ``cleaning``) -> ``windows`` -> ``features`` ->
``classifier`` -> ``selection``.

Around them: ``config`` (HoughConfig and the DerivedConfig built once per seeder),
``layers`` (the layer table a detector gives the engine), ``provenance`` (the engine
settings a model's card records), ``metrics`` (the paper's truth metrics),
``torchfill`` (the fill in torch, for GPUs) and ``reference`` (the simple
implementations the tests hold the stages to).
"""
