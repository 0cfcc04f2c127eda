"""Training of the CNN peak filter (the ``train`` extra: torch, onnx).

The data and the settings:

- ``data``: windows and labels of every peak from the chain's Parquet datasets;
  the q/pT-flattening sample weights;
- ``windows``: windows files (``.npz`` and the JSON naming their datasets);
- ``config``: the training's settings (TrainConfig), the input normalization and
  the engine the studies run;
- ``sampling``: the split by event, the subsampling and the loss weights.

The networks (torch):

- ``models``: nominal (the paper's network), medium, small and fast;
- ``train``: seeded training with early stopping on validation AUC and checkpoints;
- ``export``: ONNX export checked against torch, with its card and test plots;
- ``search``: the hyper-parameter search (the ``search`` extra: optuna).

The figures:

- ``metrics``: ROC, AUC, confusion matrix and their plots;
- ``card``: the JSON model card;
- ``stages``: peak metrics summed over events, stage by stage;
- ``evaluate``: models on a dataset, and their inference cost;
- ``working_point``: the card's threshold from a validation dataset.

``cli`` is the ``acts-hough train`` command (``scripts/train_cnn.py``). Only ``models``, ``train``,
``export`` and ``search`` need torch (importing them without it raises
``acts_hough.extras.MissingExtra``, which names the extra).
"""
