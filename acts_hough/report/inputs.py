"""Which run each section reports on: the single-muon run, the ttbar run, the runs of the
model comparison and the others."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from acts_hough.hough.classifier import DEFAULT_MODEL
from acts_hough.report.runs import Run, RunError


@dataclass
class Inputs:
    muon: Run | None = None  # single muons, <mu> = 0
    ttbar: Run | None = None  # ttbar, <mu> = 200 (or the highest pile-up given)
    compare: list = field(default_factory=list)  # [(label, Run)] for the model comparison
    others: list = field(default_factory=list)

    @property
    def main(self) -> Run | None:
        """The run of the sections about one run (the seeder's insides, the timing): ttbar first."""
        return self.ttbar or self.muon

    def with_both_seeders(self) -> Run | None:
        """The ttbar run when it ran both seeders, else the first run that did."""
        def both(r):
            return r is not None and {"hough", "triplet"} <= set(r.seeders)

        if both(self.ttbar):
            return self.ttbar
        cands = [r for r in [self.ttbar, self.muon, *self.others] if both(r)]
        return cands[0] if cands else None

    def set_others(self, runs) -> None:
        """The runs of ``runs`` that are neither main run nor compared."""
        used = {id(self.muon), id(self.ttbar)} | {id(r) for _, r in self.compare}
        self.others = [r for r in runs if id(r) not in used]


def select_inputs(runs, compare=None) -> Inputs:
    """Pick the single-muon <mu>=0 run and the ttbar run (highest pile-up, most events)."""
    inp = Inputs()
    muons = [r for r in runs if r.kind == "muon" and r.pileup == 0]
    # the ttbar run: highest pile-up, then most events, then one with a CNN (the default first)
    def rank(r):
        return (r.pileup, r.events, r.has_filter, r.model_label == DEFAULT_MODEL)

    ttbars = sorted((r for r in runs if r.kind == "ttbar"), key=rank, reverse=True)
    muons.sort(key=lambda r: (r.events, r.has_filter, r.model_label == DEFAULT_MODEL), reverse=True)
    inp.ttbar = ttbars[0] if ttbars else None
    if muons and inp.ttbar is not None and inp.ttbar.has_filter:
        # the single-muon run with the same classifier as the ttbar run, when there is one
        same = [r for r in muons if r.classifier and Path(r.classifier).name == Path(inp.ttbar.classifier).name]
        muons = same + [r for r in muons if r not in same]
    inp.muon = muons[0] if muons else None
    if compare:
        inp.compare = list(compare)
    else:
        # ttbar runs with distinct classifier models, labelled from their summaries
        seen = {}
        for r in ttbars:
            if r.has_filter and r.model_label not in seen:
                seen[r.model_label] = r
        if len(seen) >= 2:
            inp.compare = list(seen.items())
    inp.set_others(runs)
    return inp


def load_inputs(run_dirs, compare=None, ttbar=None, muons=None) -> Inputs:
    """Load the runs (each folder once) and pick the inputs.

    ``compare``: [(label, folder)]; ``ttbar`` / ``muons``: folders that override the
    automatic choice of the main runs.
    """
    loaded = {}

    def load(p, label=None):
        key = (Path(p).resolve(), label)
        if key not in loaded:
            loaded[key] = Run.load(p, label=label)
        return loaded[key]

    runs = [load(p) for p in run_dirs]
    forced = {}
    for what, p in (("ttbar", ttbar), ("muon", muons)):
        if p is not None:
            r = load(p)
            if r.kind != what:
                raise RunError(f"{p}: expected a {what} run, got {r.sample!r}")
            forced[what] = r
            if r not in runs:
                runs.append(r)
    comp = [(lab, load(p, label=lab)) for lab, p in (compare or [])]
    inputs = select_inputs(runs, comp)
    if "ttbar" in forced:
        inputs.ttbar = forced["ttbar"]
    if "muon" in forced:
        inputs.muon = forced["muon"]
    inputs.set_others(runs)
    return inputs
