"""One output folder of ``scripts/full_chain_odd.py``: summary, histograms, timing."""

from __future__ import annotations

import json
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from acts_hough import histograms as H
from acts_hough.report.binned import Hist
from acts_hough.timing import FILE_NAME as TIMING_FILE
from acts_hough.timing import read_timing


class RunError(ValueError):
    """A folder that is not a usable chain output."""


@dataclass(eq=False)  # compared by identity (histograms are arrays)
class Run:
    path: Path
    summary: dict
    label: str = ""
    _hists: dict | None = field(default=None, repr=False)

    # ------------------------------------------------------------------ loading
    @classmethod
    def load(cls, path, label: str | None = None) -> Run:
        path = Path(path)
        sj = path / "summary.json"
        if not sj.is_file():
            raise RunError(f"{path}: no summary.json (not a full_chain_odd.py output folder)")
        try:
            summary = json.loads(sj.read_text())
        except json.JSONDecodeError as exc:
            raise RunError(f"{sj}: not valid JSON ({exc})") from None
        if "seeders" not in summary:
            raise RunError(f"{sj}: no 'seeders' entry")
        run = cls(path=path, summary=summary)
        run.label = label or run.model_label or path.name
        return run

    @property
    def hists(self) -> dict:
        if self._hists is None:
            self._hists = {}
            root = self.path / (self.summary.get("histograms") or H.FILE_NAME)
            if root.is_file():
                import uproot

                with uproot.open(root) as f:
                    for name, cls in f.classnames(cycle=False).items():
                        if cls.startswith("TH1"):
                            h = f[name]
                            self._hists[name] = (
                                np.asarray(h.values(), dtype=np.float64),
                                np.asarray(h.axis().edges(), dtype=np.float64),
                            )
        return self._hists

    def peak_hist(self, stage: str, quantity: str, variable: str) -> Hist | None:
        """The Hough seeder's peak ``quantity`` at ``stage`` vs ``variable``, or None."""
        return self.hist(H.peak_histogram(stage, quantity, variable))

    def hist(self, name: str) -> Hist | None:
        """The ``name`` ratio with its ``_passed``/``_total`` (and ``_sumsq``) parts, or None."""
        p, t = self.hists.get(H.part(name, H.PASSED)), self.hists.get(H.part(name, H.TOTAL))
        if p is None or t is None:
            return None
        sq = self.hists.get(H.part(name, H.SUMSQ))
        return Hist(edges=p[1], passed=p[0], total=t[0], sumsq=None if sq is None else sq[0])

    # --------------------------------------------------------------- properties
    @property
    def events(self) -> int:
        return int(self.summary.get("events") or 0)

    @property
    def sample(self) -> str:
        return str(self.summary.get("sample") or "")

    @property
    def pileup(self) -> float:
        m = re.search(r"<mu>\s*=\s*([0-9.eE+-]+)", self.sample)
        return float(m.group(1)) if m else 0.0

    @property
    def kind(self) -> str:
        """'ttbar', 'muon' (gun, any pile-up) or 'other'."""
        s = self.sample.lower()
        if s.startswith("ttbar"):
            return "ttbar"
        if "muon" in s or "gun" in s:
            return "muon"
        return "other"

    @property
    def seeders(self) -> dict:
        return self.summary.get("seeders") or {}

    @property
    def peaks(self) -> dict:
        return (self.seeders.get("hough") or {}).get("peaks") or {}

    @property
    def classifier(self) -> str | None:
        eng = (self.seeders.get("hough") or {}).get("engine") or {}
        return eng.get("classifier")

    @property
    def model_label(self) -> str | None:
        """'nominal' for models/peak_cnn_nominal.onnx, the file stem otherwise; None without."""
        c = self.classifier
        if not c:
            return None
        stem = Path(c).stem
        return stem[len("peak_cnn_"):] if stem.startswith("peak_cnn_") else stem

    @property
    def has_filter(self) -> bool:
        return bool(self.classifier)

    def timing(self) -> list[tuple[str, float]]:
        """(identifier, seconds per event) of the Sequencer's timing.csv, in order."""
        return read_timing(self.path / TIMING_FILE)

    def describe(self) -> str:
        model = f", classifier {self.model_label}" if self.has_filter else ", no classifier"
        seeders = "+".join(self.seeders)
        return f"{self.path.name}: {self.sample}, {self.events} events, {seeders}{model}"
