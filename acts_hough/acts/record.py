"""The run record: what the chain's Python algorithms hand on to each other and to the summary.

One :class:`HoughRunRecord`, created by the caller, is given to the
``HoughSeedingAlgorithm`` and to the ``EventCollector``:

- the seeding algorithm attaches its seeder (:meth:`attach_seeder`) and adds, per
  event, its figures and, with ``keep_engine_output``, the engine's input and result
  (:meth:`add_seeding`);
- the collector takes that output (:meth:`take_engine_output`, once: the bulky peaks
  go when evaluated) and adds what it computed from it and from the truth
  (:meth:`add_collected`);
- the summary reads the records once the Sequencer has run.

All methods are thread safe (the Sequencer runs events on several threads).
"""

from __future__ import annotations

import threading
from dataclasses import dataclass

import numpy as np

from acts_hough.edm import SpacePoints


@dataclass(frozen=True)
class SeederInfo:
    """The Hough seeder of the run, as it runs (its model resolved)."""

    config: object  # acts_hough.HoughConfig
    profile: object  # acts_hough.hough.layers.DetectorProfile
    classifier_threshold: float | None
    classify: str
    network: dict | None = None  # which network runs and why (HoughSeeder.network)


@dataclass
class SeedingRecord:
    """One event's figures of the Hough seeding algorithm."""

    n_space_points: int
    n_seeds: int
    n_peaks: int
    timings: dict  # the engine's stages and "engine", its whole run (s)
    convert_s: float
    write_s: float


@dataclass
class EngineOutput:
    """One event's engine input and result, and each point's measurement index."""

    points: SpacePoints
    measurement_index: np.ndarray
    result: object  # acts_hough.hough.seeder.EventResult


@dataclass
class CollectedEvent:
    """What the EventCollector computed for one event."""

    truth_s: float  # the measurement -> particle association
    n_selected: int | None  # selected (reconstructable) particles
    peak_performance: dict | None  # {"finding": PeakPerformance, "filtering": ...}
    dataset_rows: tuple | None  # (particle columns, hit columns or None)
    truth_vertices: dict | None = None  # acts_hough.acts.vertexing.truth_vertices


class HoughRunRecord:
    """Per-event records of the run, keyed by event number (thread safe)."""

    def __init__(self, keep_engine_output: bool = False):
        """``keep_engine_output``: the seeding algorithm hands on every event's engine
        input and result, until :meth:`take_engine_output` takes them (the collector)."""
        self.keep_engine_output = keep_engine_output
        self.seeder: SeederInfo | None = None
        self._lock = threading.Lock()
        self._seeding: dict[int, SeedingRecord] = {}
        self._engine: dict[int, EngineOutput] = {}
        self._collected: dict[int, CollectedEvent] = {}

    def attach_seeder(self, info: SeederInfo) -> None:
        with self._lock:
            if self.seeder is not None:
                raise ValueError("this HoughRunRecord already records a Hough seeder: one record per seeder")
            self.seeder = info

    def add_seeding(self, event: int, record: SeedingRecord, output: EngineOutput | None = None) -> None:
        with self._lock:
            self._seeding[event] = record
            if output is not None and self.keep_engine_output:
                self._engine[event] = output

    def take_engine_output(self, event: int) -> EngineOutput | None:
        with self._lock:
            return self._engine.pop(event, None)

    def add_collected(self, event: int, collected: CollectedEvent) -> None:
        with self._lock:
            self._collected[event] = collected

    # ------------------------------------------------------------- after the run

    def seeding(self) -> list[SeedingRecord]:
        """The seeding records, by event number."""
        with self._lock:
            return [self._seeding[e] for e in sorted(self._seeding)]

    def collected(self) -> dict[int, CollectedEvent]:
        """The collected events, by event number."""
        with self._lock:
            return {e: self._collected[e] for e in sorted(self._collected)}

    def peak_performance(self) -> dict:
        """{event: {"finding": PeakPerformance, "filtering": ...}} of the events with peaks."""
        return {e: c.peak_performance for e, c in self.collected().items() if c.peak_performance is not None}

    def dataset_rows(self) -> dict:
        """{event: (particle columns, hit columns or None)} of the events kept for the dataset."""
        return {e: c.dataset_rows for e, c in self.collected().items() if c.dataset_rows is not None}
