"""The peak classifiers (torch): the paper's nominal CNN and the compact medium / small ones.

Every model takes ``image`` (N, 1, 32, 32), already normalized, and ``qpt`` (N, 1),
and returns two logits (fake, true); the exported ONNX graph appends the softmax.

- ``nominal``: the paper's network. Two Conv-Conv-MaxPool blocks of 3x3 kernels
  (32 then 64 filters, ReLU, no padding as in Keras' default), dropout 0.25 after
  each pooling, flatten, Dense 64; q/pT concatenated; Dense 64 ReLU, dropout 0.5,
  Dense 2. 171,810 parameters, about 14 M multiply-adds per window.
- ``medium`` / ``small``: five blocks from a 9x9 first kernel (then 5x5 and 3x3),
  ``base`` = 32 / 16 filters halving per block (floor 4), Swish (SiLU) activations,
  2x2 max pooling after the first four blocks, dropout only after the first two
  blocks; flatten, Dense 32 Swish, q/pT concatenated, Dense 32 Swish, Dense 2.
"""

from __future__ import annotations

import torch
from torch import nn

WINDOW = 32


class NominalCNN(nn.Module):
    def __init__(self, window: int = WINDOW, dropout_conv: float = 0.25, dropout_dense: float = 0.5,
                 filters=(32, 64), dense: int = 64):
        super().__init__()
        f1, f2 = filters
        self.features = nn.Sequential(
            nn.Conv2d(1, f1, 3), nn.ReLU(),
            nn.Conv2d(f1, f1, 3), nn.ReLU(),
            nn.MaxPool2d(2), nn.Dropout(dropout_conv),
            nn.Conv2d(f1, f2, 3), nn.ReLU(),
            nn.Conv2d(f2, f2, 3), nn.ReLU(),
            nn.MaxPool2d(2), nn.Dropout(dropout_conv),
            nn.Flatten(),
        )
        side = ((window - 4) // 2 - 4) // 2
        self.latent = nn.Linear(f2 * side * side, dense)
        self.head = nn.Sequential(
            nn.Linear(dense + 1, dense), nn.ReLU(), nn.Dropout(dropout_dense), nn.Linear(dense, 2)
        )

    def forward(self, image, qpt):
        z = self.latent(self.features(image))
        return self.head(torch.cat([z, qpt], dim=1))


class CompactCNN(nn.Module):
    """Five blocks, 9x9 first kernel, filters halving per block, Swish."""

    def __init__(self, base: int = 32, window: int = WINDOW, kernels=(9, 5, 3, 3, 3),
                 dropout_early: float = 0.15, dense: int = 32, min_filters: int = 4):
        super().__init__()
        layers = []
        c_in, side = 1, window
        filters = [max(base >> i, min_filters) for i in range(len(kernels))]
        for i, (k, f) in enumerate(zip(kernels, filters, strict=True)):
            layers += [nn.Conv2d(c_in, f, k, padding=k // 2), nn.SiLU()]
            if i < len(kernels) - 1 and side >= 4:
                layers.append(nn.MaxPool2d(2))
                side //= 2
            if i < 2 and dropout_early > 0:
                layers.append(nn.Dropout(dropout_early))
            c_in = f
        layers.append(nn.Flatten())
        self.features = nn.Sequential(*layers)
        self.latent = nn.Sequential(nn.Linear(c_in * side * side, dense), nn.SiLU())
        self.head = nn.Sequential(nn.Linear(dense + 1, dense), nn.SiLU(), nn.Linear(dense, 2))
        self.filters = filters

    def forward(self, image, qpt):
        z = self.latent(self.features(image))
        return self.head(torch.cat([z, qpt], dim=1))


class FastCNN(nn.Module):
    """A classifier cheap enough for every event on one CPU core (not in the paper).

    It looks at the central 16 x 16 bins of the window (a true peak's structure
    lies within a few bins of its centre), with two small Conv-MaxPool blocks:
    about 1e5 multiply-adds per window, 140 times fewer than the nominal network.
    """

    def __init__(self, window: int = WINDOW, crop: int = 16, filters=(8, 16), dense: int = 32):
        super().__init__()
        self.lo = (window - crop) // 2
        self.hi = self.lo + crop
        f1, f2 = filters
        self.features = nn.Sequential(
            nn.Conv2d(1, f1, 3, padding=1), nn.ReLU(), nn.MaxPool2d(2),
            nn.Conv2d(f1, f2, 3, padding=1), nn.ReLU(), nn.MaxPool2d(2),
            nn.Flatten(),
        )
        self.latent = nn.Sequential(nn.Linear(f2 * (crop // 4) ** 2, dense), nn.ReLU())
        self.head = nn.Sequential(nn.Linear(dense + 1, dense), nn.ReLU(), nn.Linear(dense, 2))

    def forward(self, image, qpt):
        z = self.latent(self.features(image[:, :, self.lo : self.hi, self.lo : self.hi]))
        return self.head(torch.cat([z, qpt], dim=1))


ARCHITECTURES = {
    "nominal": dict(cls=NominalCNN, kwargs={}),
    "medium": dict(cls=CompactCNN, kwargs={"base": 32}),
    "small": dict(cls=CompactCNN, kwargs={"base": 16}),
    "fast": dict(cls=FastCNN, kwargs={}),
}


def build_model(name: str, **overrides) -> nn.Module:
    if name not in ARCHITECTURES:
        raise ValueError(f"unknown architecture {name!r}; choose from {sorted(ARCHITECTURES)}")
    spec = ARCHITECTURES[name]
    return spec["cls"](**{**spec["kwargs"], **overrides})


def n_parameters(model: nn.Module) -> int:
    return int(sum(p.numel() for p in model.parameters() if p.requires_grad))


def describe(model: nn.Module) -> list[str]:
    """One line per leaf layer, for the model card."""
    return [f"{name}: {m}" for name, m in model.named_modules() if len(list(m.children())) == 0]


def multiply_adds(model: nn.Module, window: int = WINDOW) -> int:
    """Multiply-adds of one window (convolutions and dense layers)."""
    total = 0
    hooks = []

    def conv_hook(m, inp, out):
        nonlocal total
        total += out.numel() // out.shape[0] * (m.in_channels // m.groups) * m.kernel_size[0] * m.kernel_size[1]

    def lin_hook(m, inp, out):
        nonlocal total
        total += m.in_features * m.out_features

    for m in model.modules():
        if isinstance(m, nn.Conv2d):
            hooks.append(m.register_forward_hook(conv_hook))
        elif isinstance(m, nn.Linear):
            hooks.append(m.register_forward_hook(lin_hook))
    was = model.training
    model.eval()
    with torch.no_grad():
        model(torch.zeros(1, 1, window, window), torch.zeros(1, 1))
    model.train(was)
    for h in hooks:
        h.remove()
    return int(total)
