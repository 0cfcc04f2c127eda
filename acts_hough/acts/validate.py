"""``acts-hough validate``: the ODD replica (acts_hough.detectors.odd) against the real ODD.

1. Hits on modules: the fraction of the real ColliderML hits (Geant4, 3 T, three
   ttbar events in tests/data/colliderml_event_display) within a distance cut of a
   sensitive module of the same volume and layer, per sub-detector.
2. Hits per particle: simulated muons (Fatras on the replica, 3 T, pT 1-10 GeV) against
   the real particles above 1 GeV, in bins of |eta|.
3. Material: x/X0 per layer at eta = 0 (straight rays, |eta| < 0.067 as the reference)
   against the table, and per sub-detector against the ODD's Geant4 reference.
4. ``--check-table``: the package's layout against the JSON table.

Examples:
    acts-hough validate                      # all, 200 muons
    acts-hough validate --skip-sim --json out.json
"""

from __future__ import annotations

import csv
import glob
import json
import math
import tempfile
import time
from pathlib import Path

import numpy as np

from acts_hough.cli_options import add_bfield_option
from acts_hough.detectors.odd import checks
from acts_hough.detectors.odd import layout as L
from acts_hough.io.event_display import read_event_display

#: the repository's copy of the ColliderML events and the ODD table (tests/data/README.md)
DATA = Path(__file__).resolve().parents[2] / "tests" / "data"
ETA_BINS = (0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0)
CUTS_MM = (0.005, 0.02, 0.05, 0.2, 1.0)


def load_real_events(folder):
    """The ColliderML events of ``folder`` (acts_hough.io.event_display)."""
    return [read_event_display(f) for f in sorted(Path(folder).glob("event_*.json"))]


def hits_on_surfaces(events):
    H = np.concatenate([np.column_stack([ev.hits[k] for k in ("x", "y", "z", "volume_id")]) for ev in events])
    out = {}
    dist = np.full(len(H), np.inf)
    for v in np.unique(H[:, 3]).astype(int):
        s = H[:, 3] == v
        dist[s], _ = checks.hit_distances(v, H[s, 0], H[s, 1], H[s, 2])
    for name, vols in L.VOLUMES.items():
        s = np.isin(H[:, 3], vols)
        d = dist[s]
        out[name] = {
            "hits": int(s.sum()),
            "fraction_within_mm": {str(c): float((d < c).mean()) for c in CUTS_MM},
            "median_mm": float(np.median(d)),
            "max_mm": float(d.max()),
        }
    return out


def hits_per_particle(eta, n):
    eta, n = np.asarray(eta), np.asarray(n)
    rows = []
    for lo, hi in zip(ETA_BINS[:-1], ETA_BINS[1:], strict=True):
        s = (eta >= lo) & (eta < hi)
        rows.append({
            "abs_eta": [lo, hi],
            "particles": int(s.sum()),
            "mean_hits": float(n[s].mean()) if s.any() else None,
            "std_hits": float(n[s].std()) if s.any() else None,
        })
    return rows


def real_hits_per_particle(events, pt_min=1.0):
    """Hits per real particle above ``pt_min`` in bins of |eta| (the particles' eta of
    acts_hough.io.event_display, the one ``acts-hough process`` uses)."""
    eta, n = [], []
    for ev in events:
        p = ev.particles
        for k in np.flatnonzero(p.pt >= pt_min):
            eta.append(abs(p.eta[k]))
            n.append(int(np.sum(ev.hits["particle_id"] == p.particle_id[k])))
    return hits_per_particle(eta, n)


_BARCODE = ("particle_id_pv", "particle_id_sv", "particle_id_part", "particle_id_gen", "particle_id_subpart")


def _barcode(row):
    return tuple(int(row[k]) for k in _BARCODE)


def simulate_muons(n_events, n_muons, bfield, seed=7, threads=1):
    """Fatras muons on the replica; returns (|eta|, hits) per particle and a summary."""
    import acts

    from acts_hough.acts.odd_muons import muon_gun_sequence
    from acts_hough.acts.odd_setup import build_odd

    t0 = time.perf_counter()
    odd = build_odd(bfield_tesla=bfield)
    t_build = time.perf_counter() - t0
    with tempfile.TemporaryDirectory(prefix="validate_odd_") as tmp:
        s = muon_gun_sequence(odd, tmp, events=n_events, muons=n_muons, pt_gev=(1.0, 10.0),
                              eta=(-3.0, 3.0), vertex_sigma_mm=(0.0125, 55.5), seed=seed,
                              threads=threads, write_particles=True)
        t0 = time.perf_counter()
        s.run()
        t_run = time.perf_counter() - t0
        eta, n, vols, layers_hit = [], [], {}, set()
        for f in sorted(glob.glob(f"{tmp}/event*-hits.csv")):
            pf = f.replace("-hits.csv", "-particles.csv")
            parts = {}
            with open(pf) as fh:
                rows = list(csv.DictReader(fh))
                for row in rows:
                    px, py, pz = float(row["px"]), float(row["py"]), float(row["pz"])
                    parts[_barcode(row)] = abs(math.asinh(pz / math.hypot(px, py)))
            count = {}
            with open(f) as fh:
                for row in csv.DictReader(fh):
                    pid = _barcode(row)
                    gid = acts.GeometryIdentifier(int(row["geometry_id"]))
                    if gid.volume not in sum(L.VOLUMES.values(), ()):
                        continue
                    vols[gid.volume] = vols.get(gid.volume, 0) + 1
                    layers_hit.add((gid.volume, gid.layer))
                    count[pid] = count.get(pid, 0) + 1
            for pid, e in parts.items():
                eta.append(e)
                n.append(count.get(pid, 0))
    return eta, n, {"build_s": t_build, "run_s": t_run, "hits_per_volume": vols,
                    "layers_with_hits": len(layers_hit), "particles": len(n)}


def material_eta0(n_rays=4000, seed=3):
    rng = np.random.default_rng(seed)
    phi = rng.uniform(-math.pi, math.pi, n_rays)
    eta = rng.uniform(-0.067, 0.067, n_rays)
    per_layer, per_sub = [], {k: 0.0 for k in L.VOLUMES}
    for lay in L.layers(kind="barrel"):
        x = checks.ray_material(lay, phi, eta)
        per_layer.append({"volume": lay.volume_id, "layer": lay.layer_id, "x_over_X0": float(x.mean()),
                          "table_at_z0": lay.x0_at_z0, "table_area_average": lay.x0})
        per_sub[L.subdetector_of(lay.volume_id)] += float(x.mean())
    bp = float(checks.cylinder_material(L.BEAM_PIPE, eta).mean())
    pst = float(checks.cylinder_material(L.PST, eta).mean())
    per_sub["short_strip"] += pst
    ref = L.MATERIAL_REFERENCE_ETA0
    return {
        "layers": per_layer,
        "beampipe": {"replica": bp, "reference": ref["beampipe"]},
        "pst": pst,
        "subdetectors": {k: {"replica": v, "reference": ref[k]} for k, v in per_sub.items()},
    }


def acts_material_check(n=200):
    """The material ACTS holds on a sample of sensitive surfaces equals the layout's."""
    import re

    import acts

    from acts_hough.acts.odd_geometry import build_odd_geometry

    g = build_odd_geometry()
    gctx = acts.GeometryContext.dangerouslyDefaultConstruct()
    worst = 0.0
    surfaces = g.surfaces()
    step = max(1, len(surfaces) // n)
    for srf in surfaces[::step]:
        gid = srf.geometryId
        if gid.volume not in sum(L.VOLUMES.values(), ()) or (gid.volume, gid.layer) not in g.modules:
            continue
        m = re.search(r"x0=([0-9.eE+-]+)\|.*\|t=([0-9.eE+-]+)", srf.surfaceMaterial.toString())
        mods = checks.layer_modules(gid.volume, gid.layer)
        c = srf.center(gctx)
        i = int(np.argmin(((mods.centre - np.array([c[0], c[1], c[2]])) ** 2).sum(1)))
        worst = max(worst, abs(float(m.group(2)) / float(m.group(1)) - mods.x0[i]))
    return worst


def check_table(path):
    d = json.loads(Path(path).read_text())
    problems = []
    for t in d["layers"]:
        lay = L.layer(t["volume_id"], t["layer_id"])
        pairs = [("n_sensitive_surfaces", lay.n_surfaces), ("thickness_x0", lay.x0),
                 ("sensor_thickness_mm", lay.sensor_thickness)]
        if t["kind"] == "barrel":
            pairs += [("r_mm", lay.r), ("n_staves_phi", lay.n_staves), ("stave_tilt_rad", lay.tilt),
                      ("half_z_mm", lay.half_z), ("thickness_x0_at_z0", lay.x0_at_z0)]
        else:
            pairs += [("z_mm", lay.z)]
            for tr, ring in zip(t["rings"], lay.rings, strict=True):
                if tr["r_centre_mm"] != ring.r_centre:
                    problems.append(f"({lay.volume_id},{lay.layer_id}) ring r_centre table "
                                    f"{tr['r_centre_mm']} layout {ring.r_centre}")
                if tuple(tr["sensor_z_planes_mm"]) != ring.z_planes:
                    problems.append(f"({lay.volume_id},{lay.layer_id}) ring z planes differ")
        for k, v in pairs:
            if t[k] != v:
                problems.append(f"({lay.volume_id},{lay.layer_id}) {k}: table {t[k]} layout {v}")
    return problems


def add_arguments(p) -> None:
    p.description = __doc__.split("\n")[0].strip("`").replace("``", "")
    p.add_argument("--events", type=int, default=50, help="muon events (default 50)")
    p.add_argument("--muons", type=int, default=4, help="muons per event (default 4)")
    add_bfield_option(p, help="field in T (default 3, as the data)", default=L.BFIELD_COLLIDERML_T)
    p.add_argument("--skip-sim", action="store_true", help="no Fatras simulation")
    p.add_argument("--data", type=Path, default=DATA / "colliderml_event_display",
                   help="folder of ColliderML event-display JSON files (default: tests/data)")
    p.add_argument("--table", type=Path, default=DATA / "odd_tracker_geometry.json",
                   help="the ODD tracker table (default: tests/data)")
    p.add_argument("--check-table", action="store_true", help="also compare the layout with the table")
    p.add_argument("--json", type=Path, default=None, help="write the figures here")


def main(a) -> int:
    res = {}
    events = load_real_events(a.data)
    res["hits_on_surfaces"] = hits_on_surfaces(events)
    print(f"real hits: {sum(ev.n_hits for ev in events)} in {len(events)} events")
    print("fraction within d of a module of the same volume and layer:")
    print("  " + "sub-detector".ljust(12) + "hits " + " ".join(f"<{c}mm".rjust(8) for c in CUTS_MM) + "   max")
    for k, v in res["hits_on_surfaces"].items():
        print(f"  {k:12s}{v['hits']:4d} " + " ".join(f"{v['fraction_within_mm'][str(c)]:8.3f}" for c in CUTS_MM)
              + f"  {v['max_mm']:.4f}")

    res["material_eta0"] = mat = material_eta0()
    print("x/X0 at eta = 0 (|eta| < 0.067), barrel layers: replica | table at z=0 | table area average")
    for r in mat["layers"]:
        print(f"  vol {r['volume']} layer {r['layer']}: {r['x_over_X0']:.4f} | {r['table_at_z0']:.4f} | {r['table_area_average']:.4f}")
    print(f"  beam pipe: {mat['beampipe']['replica']:.4f} (reference {mat['beampipe']['reference']})")
    for k, v in mat["subdetectors"].items():
        print(f"  {k:12s} total {v['replica']:.4f} (Geant4 reference {v['reference']})")

    if a.check_table:
        res["table_differences"] = probs = check_table(a.table)
        print(f"layout vs table: {len(probs)} differences")
        for s in probs[:20]:
            print("  " + s)

    if not a.skip_sim:
        res["acts_material_max_abs_diff"] = acts_material_check()
        print(f"ACTS surface material vs layout: max |x/X0 difference| {res['acts_material_max_abs_diff']:.2e}")
        eta, n, info = simulate_muons(a.events, a.muons, a.bfield)
        res["simulation"] = info
        sim = hits_per_particle(eta, n)
        real = real_hits_per_particle(events)
        res["hits_per_particle"] = {"muons_replica": sim, "real_particles_above_1GeV": real}
        print(f"Fatras on the replica ({a.bfield:g} T): build {info['build_s']:.2f} s, "
              f"run {info['run_s']:.1f} s, {info['particles']} muons, layers with hits {info['layers_with_hits']}")
        print("hits per particle: |eta| bin: replica muons (n) | real particles > 1 GeV (n)")
        for s_, r_ in zip(sim, real, strict=True):
            f = lambda x: "  n/a" if x["mean_hits"] is None else f"{x['mean_hits']:5.1f} +- {x['std_hits']:4.1f}"  # noqa: E731
            print(f"  {s_['abs_eta'][0]:.1f}-{s_['abs_eta'][1]:.1f}: {f(s_)} ({s_['particles']:3d}) | "
                  f"{f(r_)} ({r_['particles']:3d})")
    if a.json:
        a.json.write_text(json.dumps(res, indent=1))
    return 0

