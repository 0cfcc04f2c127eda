"""The scan that chose the ``tuned`` GridTriplet settings (issue 25): every candidate a
branch of one chain job, so all see the same events, beside ACTS's defaults.

    python benchmarks/triplet_scan.py -n 3 --seed 2501 -o out/triplet_scan        # one-at-a-time scan
    python benchmarks/triplet_scan.py -n 3 --seed 2502 --combine A B ... -o out/s2 # given candidates

Candidates start from ACTS's physmon ODD settings as acts PR #6132 retunes them
(``retuned``) and change one setting at a time (``--combine`` takes candidate names
joined by ``+``, e.g. ``dr120+ip3``). The rule: the lowest seeding + parameter
estimation + CKF time per event at a CKF efficiency at least the default's - 0.2
points (``--tolerance``). Run it on training seeds only, never on the seeds of the
figures. Prints one row per candidate and writes OUT/triplet_scan.json.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

MM = 1.0  # ACTS's units: mm, GeV
#: the one-at-a-time changes from ``retuned``
CHANGES = {
    "dr60": {"deltaRMax": 60 * MM},
    "dr120": {"deltaRMax": 120 * MM},
    "drmin10": {"deltaRMin": 10 * MM},
    "drmin5": {"deltaRMin": 5 * MM},
    "drmin1": {"deltaRMin": 1 * MM},
    "ip3": {"impactMax": 3 * MM},
    "ip8": {"impactMax": 8 * MM},
    "ms5": {"sigmaScattering": 5},
    "rl01": {"radLengthPerSeed": 0.1},
    "spm2": {"maxSeedsPerSpM": 2},
    "dz250": {"deltaZMin": -250 * MM, "deltaZMax": 250 * MM},
    "nodz": {"deltaZMin": -float("inf"), "deltaZMax": float("inf")},
    "pt07": {"minPt": 0.7},
}


def candidates(combine) -> dict:
    """{name: settings} of the scan: the retuned base and its changes (or the combinations asked)."""
    from acts_hough.acts.stock_seeders import TRIPLET_CONFIGS

    base = TRIPLET_CONFIGS["retuned"]
    if combine:
        out = {}
        for name in combine:
            settings = dict(base)
            for part in name.split("+"):
                settings.update(CHANGES[part])
            out[f"scan_{name}"] = settings
        return out
    return {"scan_retuned": dict(base), **{f"scan_{k}": {**base, **v} for k, v in CHANGES.items()}}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("-n", "--events", type=int, default=3)
    ap.add_argument("--seed", type=int, default=2501, help="a training seed (default 2501)")
    ap.add_argument("--pileup", type=float, default=200.0)
    ap.add_argument("--combine", nargs="+", default=None, help="candidates: names of CHANGES joined by +")
    ap.add_argument("--tolerance", type=float, default=0.002, help="efficiency below the default's allowed")
    ap.add_argument("-o", "--output", type=Path, default=Path("out/triplet_scan"))
    args = ap.parse_args(argv)

    from acts_hough.acts import fullchain
    from acts_hough.acts.stock_seeders import TRIPLET_CONFIGS

    scan = candidates(args.combine)
    TRIPLET_CONFIGS.update(scan)  # this process only
    chain_args = fullchain.parse_args(["--ttbar", "--ttbar-pu", f"{args.pileup:g}", "-n", str(args.events),
                                       "--seed", str(args.seed), "--seeding", "triplet", "-j", "1",
                                       "--no-dataset", "--no-vertexing", "-q", "-o", str(args.output)])
    chain_args.triplet_config = ["default", *scan]
    summary = fullchain.run(chain_args)
    rows = {}
    n_sel = summary["selected_particles_per_event"] * summary["events"]
    for name, e in summary["seeders"].items():
        if "error" in e:
            rows[name] = {"error": e["error"]}
            continue
        sd, tr = e["seeding"], e["tracking"]
        t = sd["time_per_event_s"] + sd["param_estimation_time_per_event_s"] + tr["time_per_event_s"]
        eff = tr["efficiency"]
        rows[name] = {"config": e["config"], "settings": TRIPLET_CONFIGS[e["config"]],
                      "ckf_efficiency": eff, "error": (eff * (1 - eff) / n_sel) ** 0.5,
                      "seeding_ckf_s": t, "seeds_per_event": sd["seeds_per_event"]}
    default = rows["triplet_default"]
    floor = default["ckf_efficiency"] - args.tolerance
    ok = {k: r for k, r in rows.items() if "ckf_efficiency" in r and r["ckf_efficiency"] >= floor}
    best = min(ok, key=lambda k: ok[k]["seeding_ckf_s"]) if ok else None
    print(f"{'branch':24s} {'CKF eff':>16s} {'seeds/ev':>9s} {'seed+CKF s/ev':>14s}")
    for k, r in rows.items():
        if "ckf_efficiency" not in r:
            print(f"{k:24s} not run: {r['error']}")
            continue
        mark = " <- fastest at >= default - tolerance" if k == best else ""
        print(f"{k:24s} {r['ckf_efficiency']:.4f} +- {r['error']:.4f} {r['seeds_per_event']:9.0f} "
              f"{r['seeding_ckf_s']:14.3f}{mark}")
    out = {"events": args.events, "seed": args.seed, "pileup": args.pileup, "tolerance": args.tolerance,
           "rule": "lowest seeding + params + CKF time with CKF efficiency >= default - tolerance",
           "rows": rows, "best": best}
    (args.output / "triplet_scan.json").write_text(json.dumps(out, indent=2, default=str) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
