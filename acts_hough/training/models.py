"""The peak classifiers (torch): the paper's nominal CNN, the compact medium / small
ones and the fast one; their size, cost and torch inference.

Every model takes ``image`` (N, 1, 32, 32), already normalized, ``qpt`` (N, 1) and,
when built with ``n_features`` > 0, ``features`` (N, n_features): the peak's seed
features (acts_hough.hough.features), joined with q/pT after the convolutions. It
returns two logits (fake, true); the exported ONNX graph appends the softmax.

- ``nominal``: the paper's network. Two Conv-Conv-MaxPool blocks of 3x3 kernels
  (32 then 64 filters, ReLU, no padding as in Keras' default), dropout 0.25 after
  each pooling, flatten, Dense 64; q/pT concatenated; Dense 64 ReLU, dropout 0.5,
  Dense 2. Without the features: 171,810 parameters, about 14 M multiply-adds per window.
- ``medium`` / ``small``: five blocks from a 9x9 first kernel (then 5x5 and 3x3),
  ``base`` = 32 / 16 filters halving per block (floor 4), Swish (SiLU) activations,
  2x2 max pooling after the first four blocks, dropout only after the first two
  blocks; flatten, Dense 32 Swish, q/pT concatenated, Dense 32 Swish, Dense 2.
- ``fast``: two strided convolutions on the window's central 16x16 bins (FastCNN).
"""

from __future__ import annotations

import numpy as np

from acts_hough.extras import require

torch = require("torch", "the CNN models (acts_hough.training.models)")
nn = torch.nn

WINDOW = 32


class _Joined(nn.Module):
    """Base: the convolutional latent vector, q/pT and the features into the head."""

    n_features = 0

    def forward(self, image, qpt, features=None):
        parts = [self.latent(self.features(self.crop(image))), qpt]
        if self.n_features:
            if features is None:
                raise ValueError(f"this model needs the peak features ({self.n_features} per window)")
            parts.append(features)
        return self.head(torch.cat(parts, dim=1))

    def crop(self, image):
        return image


class NominalCNN(_Joined):
    def __init__(self, window: int = WINDOW, dropout_conv: float = 0.25, dropout_dense: float = 0.5,
                 filters=(32, 64), dense: int = 64, n_features: int = 0):
        super().__init__()
        self.n_features = n_features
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
            nn.Linear(dense + 1 + n_features, dense), nn.ReLU(), nn.Dropout(dropout_dense), nn.Linear(dense, 2)
        )


class CompactCNN(_Joined):
    """Five blocks, 9x9 first kernel, filters halving per block, Swish."""

    def __init__(self, base: int = 32, window: int = WINDOW, kernels=(9, 5, 3, 3, 3),
                 dropout_early: float = 0.15, dense: int = 32, min_filters: int = 4, n_features: int = 0):
        super().__init__()
        self.n_features = n_features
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
        self.head = nn.Sequential(nn.Linear(dense + 1 + n_features, dense), nn.SiLU(), nn.Linear(dense, 2))
        self.filters = filters


class FastCNN(_Joined):
    """A classifier cheap enough for every event on one CPU core (not in the paper).

    It looks at the central 16 x 16 bins of the window (a true peak's structure
    lies within a few bins of its centre) through two 3 x 3 convolutions of stride
    2 (no pooling: onnxruntime's small pooling and convolution kernels cost more
    per window than their multiply-adds), then the head with q/pT and the peak
    features. Its ONNX input is the 16 x 16 crop (the classifier cuts it out).
    """

    def __init__(self, window: int = WINDOW, crop: int = 16, filters=(8, 16), dense: int = 32,
                 n_features: int = 0):
        super().__init__()
        self.n_features = n_features
        self.input_window = crop
        self.lo = (window - crop) // 2
        self.hi = self.lo + crop
        f1, f2 = filters
        self.features = nn.Sequential(
            nn.Conv2d(1, f1, 3, stride=2, padding=1), nn.ReLU(),
            nn.Conv2d(f1, f2, 3, stride=2, padding=1), nn.ReLU(),
            nn.Flatten(),
        )
        self.latent = nn.Sequential(nn.Linear(f2 * (crop // 4) ** 2, dense), nn.ReLU())
        self.head = nn.Sequential(nn.Linear(dense + 1 + n_features, dense), nn.ReLU(), nn.Linear(dense, 2))

    def crop(self, image):
        if image.shape[-1] == self.input_window:  # already the crop (the ONNX graph's input)
            return image
        return image[:, :, self.lo : self.hi, self.lo : self.hi]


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


def input_window(model: nn.Module) -> int:
    """The side of the image the exported model takes (the window, or its central crop)."""
    return int(getattr(model, "input_window", WINDOW))


def multiply_adds(model: nn.Module, window: int | None = None) -> int:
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
    window = window or input_window(model)
    was = model.training
    model.eval()
    with torch.no_grad():
        model(torch.zeros(1, 1, window, window), torch.zeros(1, 1), torch.zeros(1, model.n_features))
    model.train(was)
    for h in hooks:
        h.remove()
    return int(total)


def torch_probability(model: nn.Module, image: np.ndarray, qpt: np.ndarray, features=None,
                      batch: int = 4096) -> np.ndarray:
    """P(true) from the torch model on normalized inputs (N,1,S,S), (N,1) and (N,F)."""
    model.eval()
    out = []
    with torch.no_grad():
        for a in range(0, len(qpt), batch):
            f = None if features is None else torch.from_numpy(features[a : a + batch])
            logits = model(torch.from_numpy(image[a : a + batch]), torch.from_numpy(qpt[a : a + batch]), f)
            out.append(torch.softmax(logits, dim=1)[:, 1].numpy())
    return np.concatenate(out) if out else np.zeros(0, np.float32)
