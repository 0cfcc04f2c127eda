"""Training of the CNN peak filter (needs the ``train`` extra: torch, onnx).

- ``data``: windows and labels of every peak from the chain's Parquet datasets;
  the q/pT-flattening sample weights;
- ``models``: nominal (the paper's network), medium and small;
- ``train``: seeded training with early stopping on validation AUC and checkpoints;
- ``export``: ONNX export with a dynamic batch and the JSON model card;
- ``metrics``: ROC, AUC, confusion matrix and their plots;
- ``search``: optional optuna search;
- ``cli``: the ``scripts/train_cnn.py`` command.

Only ``data`` and ``metrics`` import without torch.
"""
