"""Event generation for the ACTS chains: Pythia8 (pythia8mc) and a muon gun, as HepMC3.

The pyacts wheel has no Pythia8 plugin, so events are generated here with the PyPI
``pythia8mc`` bindings, written as HepMC3 (``pyhepmc``) and read back in the
Sequencer by ``acts.examples.hepmc3.HepMC3Reader``, which overlays the hard-scatter
file and the pile-up file and applies the beam-spot vertex spread.

Files are cached: the name holds a hash of the generation parameters (sample kind,
process settings, seed, code version) and the number of events; a file with the same
hash and at least as many events is reused. Every random number comes from the
``seed`` given here (Pythia's ``Random:seed``, numpy's generator for the gun).
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
import re
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

log = logging.getLogger(__name__)

#: bump when the content of generated files changes for the same parameters
GENERATION_VERSION = 1

#: HepMC3 files are written gzip-compressed (ACTS's reader has zlib)
SUFFIX = ".hepmc3.gz"

MUON_MASS_GEV = 0.1056583755
ELECTRON_MASS_GEV = 0.00051099895
PION_MASS_GEV = 0.13957039
PROTON_MASS_GEV = 0.93827208816


@dataclass(frozen=True)
class PythiaSample:
    """A Pythia8 sample: ``kind`` names it, ``settings`` are Pythia command strings."""

    kind: str
    settings: tuple[str, ...]
    cms_energy_gev: float = 14000.0


TTBAR = PythiaSample(
    "ttbar",
    ("Top:qqbar2ttbar = on", "Top:gg2ttbar = on"),
)
SOFTQCD = PythiaSample("softqcd", ("SoftQCD:all = on",))


#: the gun's species: name -> (|PDG id|, mass in GeV, charge sign of the positive PDG
#: id, charge: 0 = random as ACTS's randomizeCharge, else fixed)
GUN_SPECIES = {
    "mu": (13, MUON_MASS_GEV, -1, 0), "mu-": (13, MUON_MASS_GEV, -1, -1), "mu+": (13, MUON_MASS_GEV, -1, 1),
    "e": (11, ELECTRON_MASS_GEV, -1, 0), "e-": (11, ELECTRON_MASS_GEV, -1, -1),
    "e+": (11, ELECTRON_MASS_GEV, -1, 1),
    "pi": (211, PION_MASS_GEV, 1, 0), "pi-": (211, PION_MASS_GEV, 1, -1), "pi+": (211, PION_MASS_GEV, 1, 1),
}
#: PDG ids accepted for the names above (a PDG id fixes the charge)
GUN_PDG_IDS = {13: "mu-", -13: "mu+", 11: "e-", -11: "e+", 211: "pi+", -211: "pi-"}


def gun_species(values) -> tuple[str, ...]:
    """Species names from names or PDG ids (``["e-", "211"]``); ValueError naming a bad one."""
    out = []
    for v in values:
        v = str(v).strip()
        try:
            v = GUN_PDG_IDS[int(v)]
        except ValueError:
            pass
        except KeyError:
            raise ValueError(f"unsupported PDG id {v}; use one of {sorted(GUN_PDG_IDS)}") from None
        if v not in GUN_SPECIES:
            raise ValueError(f"unknown gun particle {v!r}; use {', '.join(GUN_SPECIES)} or a PDG id "
                             f"({', '.join(map(str, GUN_PDG_IDS))})")
        out.append(v)
    if not out:
        raise ValueError("the gun needs at least one particle species")
    return tuple(out)


@dataclass(frozen=True)
class ParticleGun:
    """Particles from the origin, uniform in pT, eta and phi; each particle's species
    drawn uniformly from ``species`` (names of GUN_SPECIES: "mu", "e" and "pi" have a
    random charge, "e-", "pi+", ... a fixed one)."""

    particles_per_event: int = 4
    pt_range_gev: tuple[float, float] = (1.0, 100.0)
    eta_range: tuple[float, float] = (-3.0, 3.0)
    species: tuple[str, ...] = ("mu",)
    kind: str = field(default="muongun", init=False)  # the muon gun's random stream and file name

    def __post_init__(self):
        gun_species(self.species)
        if self.species != ("mu",):
            object.__setattr__(self, "kind", "gun_" + "_".join(s.replace("+", "p").replace("-", "m")
                                                             for s in self.species))

    @property
    def label(self) -> str:
        names = {"mu": "muon", "e": "electron", "pi": "pion"}
        return "/".join(names.get(s, s) for s in self.species) + " gun"


#: the muon gun of earlier versions (same events)
MuonGun = ParticleGun


def _params_hash(sample, seed: int) -> str:
    params = {"sample": asdict(sample), "seed": int(seed), "version": GENERATION_VERSION}
    if params["sample"].get("species") == ["mu"] or params["sample"].get("species") == ("mu",):
        del params["sample"]["species"]  # the muon gun's files from before species existed
    blob = json.dumps(params, sort_keys=True, default=list).encode()
    return hashlib.sha256(blob).hexdigest()[:12]


def cached_file(cache_dir: Path, sample, seed: int, n_events: int) -> Path | None:
    """An existing file of this sample and seed with at least ``n_events`` events."""
    tag = f"{sample.kind}_{_params_hash(sample, seed)}_"
    pattern = re.compile(re.escape(tag) + r"(\d+)" + re.escape(SUFFIX) + "$")
    best = None
    if cache_dir.is_dir():
        for p in cache_dir.iterdir():
            m = pattern.match(p.name)
            if m and int(m.group(1)) >= n_events:
                if best is None or int(m.group(1)) < best[0]:
                    best = (int(m.group(1)), p)
    return None if best is None else best[1]


def generate(cache_dir, sample, seed: int, n_events: int) -> Path:
    """The HepMC3 file of ``n_events`` events of ``sample``, generated unless cached."""
    cache_dir = Path(cache_dir)
    cache_dir.mkdir(parents=True, exist_ok=True)
    found = cached_file(cache_dir, sample, seed, n_events)
    if found is not None:
        log.info("using cached %s events from %s", sample.kind, found.name)
        return found
    name = f"{sample.kind}_{_params_hash(sample, seed)}_{n_events}{SUFFIX}"
    target = cache_dir / name
    tmp = cache_dir / f".tmp-{os.getpid()}-{name}"
    t0 = time.perf_counter()
    log.info("generating %d %s events (seed %d) into %s", n_events, sample.kind, seed, target)
    try:
        if isinstance(sample, ParticleGun):
            _write_gun(tmp, sample, seed, n_events)
        else:
            _write_pythia(tmp, sample, seed, n_events)
        os.replace(tmp, target)
    finally:
        if tmp.exists():
            tmp.unlink()
    log.info("generated %d %s events in %.1f s", n_events, sample.kind, time.perf_counter() - t0)
    return target


def derived_seed(seed: int, what: str) -> int:
    """A seed in Pythia's range [1, 900000000] derived from the run seed and a label."""
    h = hashlib.sha256(f"{int(seed)}:{what}".encode()).digest()
    return 1 + int.from_bytes(h[:8], "little") % 899_999_999


class _open_hepmc:
    """A HepMC3 ascii writer into a gzip file at a fast compression level."""

    def __init__(self, path: Path):
        self.path = path

    def __enter__(self):
        import gzip

        import pyhepmc

        self._gz = gzip.open(self.path, "wb", compresslevel=1)
        self._f = pyhepmc.open(self._gz, "w")
        return self._f

    def __exit__(self, *exc):
        self._f.close()
        self._gz.close()
        return False


def _write_pythia(path: Path, sample: PythiaSample, seed: int, n_events: int) -> None:
    import pyhepmc
    import pythia8mc

    pythia = pythia8mc.Pythia("", False)
    for s in (
        f"Beams:eCM = {sample.cms_energy_gev}",
        *sample.settings,
        "Random:setSeed = on",
        f"Random:seed = {derived_seed(seed, sample.kind)}",
        "Print:quiet = on",
        "Next:numberCount = 0",
    ):
        if not pythia.readString(s):
            raise RuntimeError(f"Pythia8 rejected the setting {s!r}")
    if not pythia.init():
        raise RuntimeError(f"Pythia8 initialisation failed for sample {sample.kind!r}")
    ev = pyhepmc.GenEvent(pyhepmc.Units.GEV, pyhepmc.Units.MM)
    with _open_hepmc(path) as f:
        written = 0
        failures = 0
        while written < n_events:
            if not pythia.next():
                failures += 1
                if failures > 100 + n_events:
                    raise RuntimeError(f"Pythia8 failed to generate {sample.kind} events")
                continue
            _fill_from_pythia(ev, pythia.event, written)
            f.write(ev)
            written += 1


def _fill_from_pythia(ev, event, number: int) -> None:
    """The hadron-level record of a Pythia event as a GenEvent tree.

    Partons and the 'system' entry are dropped; every kept particle (final, or a decayed
    hadron, lepton, boson) hangs from its nearest kept ancestor's decay vertex, placed
    at the particle's production point, or from the primary vertex at the origin (the
    beam spot spread is applied by ACTS's reader).
    """
    import pyhepmc

    ev.clear()
    ev.event_number = number
    n = event.size()
    kept = np.zeros(n, dtype=bool)
    for i in range(1, n):
        p = event[i]
        kept[i] = p.statusHepMC() in (1, 2) and not p.isParton()
    root = _root_vertex(ev, event[1].e() + event[2].e())
    made = {}
    end_vertex = {}
    for i in range(1, n):
        if not kept[i]:
            continue
        p = event[i]
        part = pyhepmc.GenParticle(
            pyhepmc.FourVector(p.px(), p.py(), p.pz(), p.e()), p.id(), p.statusHepMC()
        )
        part.generated_mass = p.m()
        # nearest kept ancestor along the first-mother line
        a = p.mother1()
        while a > 0 and not kept[a]:
            a = event[a].mother1()
        if a > 0 and a in made:
            v = end_vertex.get(a)
            if v is None:
                v = pyhepmc.GenVertex(
                    pyhepmc.FourVector(p.xProd(), p.yProd(), p.zProd(), p.tProd())
                )
                ev.add_vertex(v)
                v.add_particle_in(made[a])
                end_vertex[a] = v
            v.add_particle_out(part)
        else:
            root.add_particle_out(part)
        made[i] = part


def _root_vertex(ev, sqrt_s_gev: float):
    """The primary vertex at the origin, fed by two beam protons (HepMC status 4).

    HepMC3's ascii format needs incoming particles for a vertex without position
    offset to be written, and the beams make the file a standard generator record.
    """
    import pyhepmc

    root = pyhepmc.GenVertex(pyhepmc.FourVector(0.0, 0.0, 0.0, 0.0))
    ev.add_vertex(root)
    e = 0.5 * sqrt_s_gev
    pz = np.sqrt(max(e * e - PROTON_MASS_GEV**2, 0.0))
    for sign in (1.0, -1.0):
        beam = pyhepmc.GenParticle(pyhepmc.FourVector(0.0, 0.0, sign * pz, e), 2212, 4)
        beam.generated_mass = PROTON_MASS_GEV
        root.add_particle_in(beam)
    return root


def _write_gun(path: Path, gun: ParticleGun, seed: int, n_events: int) -> None:
    import pyhepmc

    rng = np.random.default_rng(derived_seed(seed, gun.kind))
    k = gun.particles_per_event
    table = [GUN_SPECIES[s] for s in gun.species]
    with _open_hepmc(path) as f:
        for number in range(n_events):
            pt = rng.uniform(*gun.pt_range_gev, size=k)
            eta = rng.uniform(*gun.eta_range, size=k)
            phi = rng.uniform(-np.pi, np.pi, size=k)
            q = rng.choice([-1, 1], size=k)
            # one species: no draw, so the muon gun keeps its events
            which = rng.integers(0, len(table), size=k) if len(table) > 1 else np.zeros(k, int)
            mass = np.array([table[w][1] for w in which])
            px, py, pz = pt * np.cos(phi), pt * np.sin(phi), pt * np.sinh(eta)
            e = np.sqrt(px**2 + py**2 + pz**2 + mass**2)
            ev = pyhepmc.GenEvent(pyhepmc.Units.GEV, pyhepmc.Units.MM)
            ev.event_number = number
            vtx = _root_vertex(ev, 14000.0)
            for j in range(k):
                abs_pdg, _, sign_of_positive_id, fixed = table[which[j]]
                charge = fixed or int(q[j])
                # mu- and e- have positive PDG ids, pi+ has: the id's sign from the charge
                pdg = abs_pdg * charge * sign_of_positive_id
                part = pyhepmc.GenParticle(pyhepmc.FourVector(px[j], py[j], pz[j], e[j]), pdg, 1)
                part.generated_mass = float(mass[j])
                vtx.add_particle_out(part)
            f.write(ev)


def pileup_events_needed(n_events: int, mean_pu: float) -> int:
    """Enough pile-up events for a Poisson overlay of n events (a > 7 sigma margin)."""
    total = n_events * mean_pu
    return int(np.ceil(total + 7.0 * np.sqrt(total) + 10.0))
