"""Profiles derived from ACTS tracking geometries (issue 26): equal to the hand-written
presets on the ODD and the Generic detector, rules that follow a moved layout, and a
network that runs only where it was trained."""

from __future__ import annotations

import dataclasses
import warnings

import numpy as np
import pytest

from acts_hough import HoughConfig, HoughSeeder
from acts_hough.detectors.derive import LayerGeometry, derive_profile, layers_of_layout
from acts_hough.detectors.odd.profile import ODD, ODD_BARRELS, ODD_DISKS
from acts_hough.hough.layers import SubDetector, get_profile
from acts_hough.hough.provenance import trained_elsewhere, trained_on

acts = pytest.importorskip("acts")
pytestmark = pytest.mark.acts


@pytest.fixture(scope="module")
def generic_geometry():
    import acts.examples

    det = acts.examples.GenericDetector()
    return det, det.trackingGeometry()


def test_profile_of_the_generic_geometry_is_the_generic_preset(generic_geometry):
    from acts_hough.acts.geometry import compare_profiles, profile_from_tracking_geometry

    derived = profile_from_tracking_geometry(generic_geometry[1])
    assert compare_profiles(derived, "generic") == []
    assert derived.fingerprint == get_profile("generic").fingerprint
    assert derived.slice_thresholds == get_profile("generic").slice_thresholds


def test_profile_of_the_odd_geometry_is_the_odd_preset(odd_setup):
    """The passive layers a Gen3 geometry numbers (beam pipe, pixel end-plates) are left out."""
    from acts_hough.acts.geometry import (
        compare_profiles,
        layer_geometry,
        profile_from_tracking_geometry,
    )

    derived = profile_from_tracking_geometry(odd_setup.trackingGeometry)
    assert compare_profiles(derived, "odd") == []
    assert derived.fingerprint == ODD.fingerprint
    layers = {(g.volume_id, g.layer_id): g for g in layer_geometry(odd_setup.trackingGeometry)}
    assert layers[(17, 2)].barrel and 30 < layers[(17, 2)].r < 36  # the innermost pixel layer
    assert not layers[(18, 2)].barrel and layers[(18, 2)].z > 0


def test_a_differing_profile_is_described_layer_by_layer(generic_geometry):
    from acts_hough.acts.geometry import compare_profiles, profile_from_tracking_geometry

    diff = compare_profiles(profile_from_tracking_geometry(generic_geometry[1]), "odd")
    assert any("only in 'odd'" in d for d in diff) and any("only in the geometry" in d for d in diff)


def _moved(layers, dr_strips=40.0, dz_endcaps=60.0, layer_offset=20):
    """The ODD's layers with its strip barrels moved out, its end-caps in z, and other
    layer ids for the strips: a detector no preset describes."""
    out = []
    for g in layers:
        strip = g.volume_id >= 23
        if not strip:
            out.append(g)
            continue
        dr = dr_strips if g.barrel else 0.0
        dz = 0.0 if g.barrel else np.sign(g.z) * dz_endcaps
        out.append(LayerGeometry(g.volume_id, g.layer_id + layer_offset, g.r_min + dr, g.r_max + dr,
                                 g.z_min + dz, g.z_max + dz))
    return out


def test_rules_follow_a_moved_layout():
    base = layers_of_layout(ODD_BARRELS, ODD_DISKS)
    derived = derive_profile(_moved(base), "moved")
    odd = {(s.volume_id, s.layer_id): s for s in ODD.layers}
    for s in derived.layers:
        key = (s.volume_id, s.layer_id - (20 if s.volume_id >= 23 else 0))
        assert (odd[key].subdetector, odd[key].barrel) == (s.subdetector, s.barrel)
    assert derived.fingerprint != ODD.fingerprint
    assert set(derived.slice_thresholds) <= {5, 6}
    # the long-strip barrels are the coarse-z layers of data kept at strip centres
    assert {(s.volume_id, s.layer_id) for s in derived.layers
            if s.subdetector == SubDetector.LONG_STRIP and s.barrel} == {(29, 22), (29, 24)}


def test_thresholds_drop_where_a_layout_loses_layers():
    """Without its long-strip barrel, the ODD's central tracks cross 5 Hough layers: 5 there."""
    base = [g for g in layers_of_layout(ODD_BARRELS, ODD_DISKS) if not (g.volume_id == 29)]
    assert derive_profile(base).slice_thresholds[6] == 5
    assert derive_profile(layers_of_layout(ODD_BARRELS, ODD_DISKS)).slice_thresholds[6] == 6


def test_no_geometry_no_profile():
    with pytest.raises(ValueError, match="no sensitive layers"):
        derive_profile([])
    disks = [LayerGeometry(1, 2, 30.0, 100.0, 500.0, 502.0)]
    with pytest.raises(ValueError, match="no barrel volume"):
        derive_profile(disks)


def test_the_shipped_network_runs_only_where_it_was_trained():
    card = {"trained_on": trained_on(HoughConfig())}
    assert trained_elsewhere(card, HoughConfig()) == []
    assert trained_elsewhere(card, HoughConfig().with_field(2.01)) == []  # within 1%
    assert trained_elsewhere(card, HoughConfig().with_field(3.0)) == ["field 3 T, trained at 2 T"]
    assert "trained on 'odd'" in trained_elsewhere(card, HoughConfig(detector="generic"))[0]
    assert trained_elsewhere({}, HoughConfig(detector="generic")) == []  # a card that does not say
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        seeder = HoughSeeder(HoughConfig(detector="generic"))
    assert seeder.classifier is None and not seeder.network["runs"]
    assert len([w for w in caught if "was not trained here" in str(w.message)]) == 1
    assert "peak_cnn_" in str(caught[0].message) and ".json" in str(caught[0].message)
    assert HoughSeeder(HoughConfig()).network == {"model": seeder.network["model"], "runs": True,
                                                 "reason": "trained on this detector and field"}
    forced = HoughConfig(detector="generic")
    forced = dataclasses.replace(forced, classifier=dataclasses.replace(forced.classifier, force=True))
    with pytest.warns(UserWarning, match="forced to run"):
        assert HoughSeeder(forced).classifier is not None


def test_profile_for_geometry_prefers_the_named_preset(generic_geometry, odd_setup):
    from acts_hough.acts.geometry import profile_for_geometry

    assert profile_for_geometry(ODD, odd_setup.trackingGeometry) is ODD
    assert profile_for_geometry(ODD, generic_geometry[1]).name == "generic"


def test_windows_record_where_they_were_made_and_mixed_ones_are_refused(tmp_path):
    import json

    from acts_hough.training.windows import sidecar, windows_trained_on

    files = []
    for name, config in (("a", HoughConfig()), ("b", HoughConfig()), ("c", HoughConfig().with_field(3.0))):
        f = tmp_path / f"{name}.npz"
        sidecar(f).write_text(json.dumps({"trained_on": trained_on(config)}))
        files.append(f)
    assert windows_trained_on(files[:2]) == trained_on(HoughConfig())
    assert windows_trained_on(None) is None
    with pytest.raises(ValueError, match="different detectors or fields"):
        windows_trained_on(files)
