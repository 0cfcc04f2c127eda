import numpy as np

from acts_hough import WindowBatch, WindowConfig
from acts_hough.hough.windows import extract_windows


def test_shape_centring_padding_and_wrap():
    plane = np.arange(64 * 100, dtype=np.int64).reshape(64, 100) % 251
    plane = plane.astype(np.uint8)
    w = extract_windows(plane, [30, 2, 40], [50, 50, 98])
    assert w.shape == (3, 32, 32) and w.dtype == np.uint8
    assert w[0, 16, 16] == plane[30, 50]
    assert np.array_equal(w[0], plane[14:46, 34:66])
    # q/pT edge: rows above the plane are zero
    assert not w[1, :14].any() and np.array_equal(w[1, 14:], plane[0:18, 34:66])
    # phi wraps
    assert w[2, 16, 16] == plane[40, 98]
    assert w[2, 16, 18] == plane[40, 0] and w[2, 16, 31] == plane[40, 13]


def test_other_size_and_batch():
    plane = np.ones((10, 50), np.uint8)
    w = extract_windows(plane, [5], [5], WindowConfig(size=8))
    assert w.shape == (1, 8, 8)
    batch = WindowBatch.concatenate([WindowBatch(w, np.array([0.1])), WindowBatch(w, np.array([0.2]))], 8)
    # the counts keep their type (the seeder's: uint8)
    assert batch.images.dtype == np.uint8 and batch.images.shape == (2, 8, 8) and len(batch) == 2
    assert len(WindowBatch.concatenate([])) == 0
