"""Whiteboard containers -> numpy columns, fast.

``acts.SpacePointContainer`` exposes x, y, z as zero-copy numpy arrays, but the layer
key (volume, layer) and the measurement index of a point are only reachable through
each point's source links, one Python call chain per point (NOTES.md: its cost on a
ttbar event). Two facts make this cheap:

* ``SpacePointMaker`` walks its geometry selection and, inside it, the measurements
  ordered by geometry id; with a selection sorted by (volume, layer) the points come
  out with non-decreasing layer keys (and non-decreasing measurement indices, since
  digitization creates measurements in geometry order).
* So the key column is a step function of the point index and is found exactly by
  bisection: O(n_layers * log n) source-link reads instead of n. The points read while
  looking for one run's end bound the search for the next ones
  (``benchmarks/conversion_speed.py`` counts the reads).

Whether the assumption holds is checked on every event with a sample of points (and
the first and last); if it fails, the converter falls back to the per-point loop and
says so once. ``method="loop"`` forces the loop.
"""

from __future__ import annotations

import bisect
import logging

import numpy as np

log = logging.getLogger(__name__)


def _point_reader(container):
    """A function of i: (volume, layer, measurement index) of the first source link of
    point i (the binding's methods looked up once, not per point)."""
    import acts.examples

    from_source_link = acts.examples.IndexSourceLink.fromSourceLink

    def read(i: int) -> tuple[int, int, int]:
        isl = from_source_link(next(iter(container[i].sourceLinks)))
        g = isl.geometryId()
        return g.volume, g.layer, isl.index()

    return read


def _key(info) -> int:
    return (int(info[0]) << 16) | int(info[1])


def layer_run_container(runs):
    """An ``acts.SpacePointContainer`` as ``SpacePointMaker`` writes one for a geometry
    selection sorted by layer: ``runs`` of ((volume, layer), number of points), each
    point with one index source link, measurement indices counting up (positions 0).
    For the tests and the benchmark of the conversion."""
    import acts
    import acts.examples

    columns = acts.SpacePointColumns.SourceLinks | acts.SpacePointColumns.X | acts.SpacePointColumns.Y \
        | acts.SpacePointColumns.Z
    container = acts.SpacePointContainer(columns)
    index = 0
    for (volume, layer), size in runs:
        g = acts.GeometryIdentifier()
        g.volume, g.layer = volume, layer
        for _ in range(size):
            container.createSpacePoint().assignSourceLinks([acts.examples.IndexSourceLink(g, index).toSourceLink()])
            index += 1
    return container


class SpacePointConverter:
    """Converts an ``acts.SpacePointContainer`` into columns for the engine."""

    def __init__(self, method: str = "bisect", n_check: int = 64, seed: int = 0):
        if method not in ("bisect", "loop"):
            raise ValueError(f"unknown conversion method {method!r}; use 'bisect' or 'loop'")
        self.method = method
        self.n_check = n_check
        self._rng = np.random.default_rng(seed)
        self.fallbacks = 0
        #: source-link reads of the last conversion (the bisection reads each point once)
        self.reads = 0

    def convert(self, container):
        """Columns x, y, z (float64), volume, layer (int32), measurement index (int64).

        The measurement index is exact for the loop; for the bisection it is exact
        where the points map one-to-one on consecutive measurements of each layer
        (checked on the sample; otherwise the loop runs).
        """
        n = len(container) if hasattr(container, "__len__") else container.size
        x = np.asarray(container.x, dtype=np.float64)
        y = np.asarray(container.y, dtype=np.float64)
        z = np.asarray(container.z, dtype=np.float64)
        self.reads = 0
        if n == 0:
            e = np.zeros(0, dtype=np.int32)
            return x, y, z, e, e.copy(), np.zeros(0, dtype=np.int64)
        if self.method == "bisect":
            out = self._bisect(container, n)
            if out is not None:
                return (x, y, z, *out)
            self.fallbacks += 1
            if self.fallbacks == 1:
                log.warning(
                    "space points are not ordered by layer key: converting with the "
                    "per-point loop (slow); is the space-point geometry selection sorted?"
                )
        self.reads += n
        return (x, y, z, *self._loop(container, n))

    @staticmethod
    def _loop(container, n):
        read = _point_reader(container)
        vol = np.empty(n, dtype=np.int32)
        lay = np.empty(n, dtype=np.int32)
        meas = np.empty(n, dtype=np.int64)
        for i in range(n):
            vol[i], lay[i], meas[i] = read(i)
        return vol, lay, meas

    def _bisect(self, container, n):
        read = _point_reader(container)
        known = {}  # point -> (volume, layer, measurement index), every point read
        positions = []  # the points read, in order

        def info(i):
            v = known.get(i)
            if v is None:
                v = known[i] = read(i)
                bisect.insort(positions, i)
            return v

        # starts of each run of equal keys, found by bisection between known points;
        # the points read for one run narrow the search for the next ones
        starts = [0]
        lo = 0
        last_key = _key(info(n - 1))
        while (k_lo := _key(info(lo))) != last_key:
            # first index with key != k_lo in (lo, n-1]: between the last point known to
            # be in lo's run and the first known past it (n - 1 at worst)
            j = bisect.bisect_right(positions, lo)
            a = lo
            while _key(known[positions[j]]) == k_lo:
                a = positions[j]
                j += 1
            b = positions[j]
            while b - a > 1:
                m = (a + b) // 2
                if _key(info(m)) == k_lo:
                    a = m
                else:
                    b = m
            starts.append(b)
            lo = b
        starts = np.asarray(starts, dtype=np.int64)
        bounds = np.append(starts, n)
        run_len = np.diff(bounds)
        run_info = np.array([known[int(s)] for s in starts], dtype=np.int64)
        keys = (run_info[:, 0] << 16) | run_info[:, 1]
        if np.any(np.diff(keys) <= 0):
            self.reads = len(known)
            return None
        vol = np.repeat(run_info[:, 0], run_len).astype(np.int32)
        lay = np.repeat(run_info[:, 1], run_len).astype(np.int32)
        # measurement index: consecutive within a run if one point per measurement
        offset = np.repeat(run_info[:, 2] - starts, run_len)
        meas = np.arange(n, dtype=np.int64) + offset
        # check a sample (and every point already read), the last of each run included
        for i in self._rng.integers(0, n, size=min(self.n_check, n)).tolist() + (bounds[1:] - 1).tolist():
            info(i)
        self.reads = len(known)
        idx = np.fromiter(known, dtype=np.int64, count=len(known))
        seen = np.array(list(known.values()), dtype=np.int64).reshape(-1, 3)
        if not (np.array_equal(seen[:, 0], vol[idx]) and np.array_equal(seen[:, 1], lay[idx])
                and np.array_equal(seen[:, 2], meas[idx])):
            return None
        return vol, lay, meas


def barcode_id(b) -> int:
    """A particle barcode packed into one positive integer (0 is reserved for noise).

    Bits: primary vertex 16 | secondary vertex 12 | particle 16 | generation 8 |
    sub-particle 12 (values beyond a field are an error).
    """
    fields = (
        (b.vertexPrimary, 16),
        (b.vertexSecondary, 12),
        (b.particle, 16),
        (b.generation, 8),
        (b.subParticle, 12),
    )
    out = 0
    for value, bits in fields:
        value = int(value)
        if value >= 1 << bits:
            raise ValueError(f"barcode field {value} does not fit in {bits} bits")
        out = (out << bits) | value
    return out


def measurement_particles(mp_map, barcodes=None) -> np.ndarray:
    """Truth particle id of each measurement (the first particle of the multimap; 0 if none).

    ``barcodes``: the event's particles (their ``particleId``): the map is then read
    particle by particle through its inverse, a call per particle instead of a Python
    step per measurement (pybind's iterator costs 2.5 us an entry: 0.2 s of a ttbar
    PU200 event); where those particles do not account for every entry, the whole map
    is read as without them."""
    if barcodes is not None:
        out = _measurement_particles_by_particle(mp_map, barcodes)
        if out is not None:
            return out
    pairs = list(mp_map)
    n = 1 + max((int(p[0]) for p in pairs), default=-1)
    out = np.zeros(n, dtype=np.uint64)
    ids = {}
    for idx, bc in reversed(pairs):  # first entry of each key wins
        pid = ids.get(bc)
        if pid is None:
            pid = ids[bc] = barcode_id(bc)
        out[int(idx)] = pid
    return out


def _measurement_particles_by_particle(mp_map, barcodes) -> np.ndarray | None:
    """measurement_particles from the inverse map; None when ``barcodes`` miss entries."""
    inverse = mp_map.invert()
    index_parts, id_parts = [], []
    for bc in barcodes:
        rows = inverse.valuesFor(bc)
        if rows:
            index_parts.append(np.asarray(rows, np.int64))
            id_parts.append(np.full(len(rows), barcode_id(bc), np.uint64))
    if sum(len(a) for a in index_parts) != len(mp_map):
        return None
    if not index_parts:
        return np.zeros(0, np.uint64)
    index, ids = np.concatenate(index_parts), np.concatenate(id_parts)
    out = np.zeros(int(index.max()) + 1, dtype=np.uint64)
    order = np.argsort(index, kind="stable")
    index, ids = index[order], ids[order]
    first = np.ones(len(index), bool)
    first[1:] = index[1:] != index[:-1]
    out[index[first]] = ids[first]
    for i in np.unique(index[~first]).tolist():  # several particles: the multimap's first, as in order
        out[i] = barcode_id(mp_map.valuesFor(i)[0])
    return out
