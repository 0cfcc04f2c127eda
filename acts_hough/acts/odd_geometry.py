"""The ODD tracker as an ACTS (Gen3) tracking geometry, without DD4hep.

The sensitive modules (:mod:`acts_hough.detectors.odd.builder`) are ACTS JSON detector
elements (planes with a thickness, which the digitization needs, and homogeneous
material), put into a blueprint whose volume and layer ids are the ODD's (Gen1) ids.

Material: each sensitive surface carries the layer's x/X0 divided by the mean number of
surfaces a straight track crosses in that layer (barrels: the x/X0 at z = 0, which is
what the ODD's Geant4 reference gives at eta = 0; end-caps: the area average), as
silicon of the equivalent thickness. Passive: the beam pipe, the pixel support tube
and the two pixel end-plates. Services and the long-strip support rings are not in.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
import time
from dataclasses import dataclass, field

import numpy as np

from acts_hough.detectors.odd import layout as L
from acts_hough.detectors.odd.builder import Module, layer_modules


def _material_json(x0_fraction, mat=L.SILICON):
    return {
        "data": [[{"material": list(mat), "thickness": float(x0_fraction * mat[0])}]],
        "mapMaterial": True,
        "mappingType": "Default",
        "type": "homogeneous",
    }


def _transform_json(centre, R):
    return {"rotation": [float(v) for v in np.asarray(R).reshape(-1)], "translation": [float(v) for v in centre]}


def _module_json(m: Module, material=True):
    if m.bounds[0] == "rect":
        hx, hy = m.bounds[1:]
        bounds = {"type": "RectangleBounds", "values": [-hx, -hy, hx, hy]}
    else:
        hxi, hxo, hy = m.bounds[1:]
        bounds = {"type": "TrapezoidBounds", "values": [hxi, hxo, hy, 0.0]}
    e = {
        "type": "PlaneSurface",
        "bounds": bounds,
        "transform": _transform_json(m.centre, m.rotation),
        "sensitive": True,
    }
    if material:
        e["material"] = _material_json(m.x0_fraction)
    return e


@dataclass
class OddGeometry:
    """What :func:`build_odd_geometry` made: keep it alive as long as the geometry."""

    trackingGeometry: object
    elements: list  # JSON detector elements: the sensitive surfaces point at them
    passives: list  # passive surfaces
    modules: dict  # (volume, layer) -> list[Module], in the order given to ACTS
    build_s: float
    blueprint: object = None
    extra: dict = field(default_factory=dict)

    def surfaces(self, sensitive=True):
        out = []
        self.trackingGeometry.visitSurfaces(out.append, sensitive)
        return out


def _read_elements(acts_json, tmp, name, entries, thickness):
    path = os.path.join(tmp, f"{name}.json")
    with open(path, "w") as f:
        json.dump({"surfaces": entries}, f)
    opt = acts_json.SurfaceJsonOptions()
    opt.inputFile = path
    opt.jsonEntryPath = ["surfaces"]
    return acts_json.readDetectorElementsFromJson(opt, float(thickness))


def _read_passive(acts_json, tmp, name, entry):
    path = os.path.join(tmp, f"{name}.json")
    with open(path, "w") as f:
        json.dump({"surfaces": [entry]}, f)
    opt = acts_json.SurfaceJsonOptions()
    opt.inputFile = path
    opt.jsonEntryPath = ["surfaces"]
    return acts_json.readSurfaceVectorFromJson(opt)


def _cylinder_json(c: L.PassiveCylinder):
    return {
        "type": "CylinderSurface",
        "bounds": {"type": "CylinderBounds", "values": [c.r, c.half_length, math.pi, 0.0, 0.0, 0.0]},
        "transform": _transform_json((0, 0, 0), np.eye(3)),
        "sensitive": False,
        "material": _material_json(c.x0, c.material),
    }


def _disc_json(d: L.PassiveDisc):
    return {
        "type": "DiscSurface",
        "bounds": {"type": "RadialBounds", "values": [d.rmin, d.rmax, math.pi, 0.0]},
        "transform": _transform_json((0, 0, d.z), np.eye(3)),
        "sensitive": False,
        "material": _material_json(d.x0, d.material),
    }


def _barrel_policy(acts, lay):
    c = acts.SurfaceArrayNavigationPolicy.Config()
    c.layerType = acts.SurfaceArrayNavigationPolicy.LayerType.Cylinder
    c.bins = (lay.n_staves, lay.n_modules_z)
    return c


def _disc_policy(acts, lay):
    c = acts.SurfaceArrayNavigationPolicy.Config()
    c.layerType = acts.SurfaceArrayNavigationPolicy.LayerType.Disc
    c.bins = (len(lay.rings), max(r.n_phi for r in lay.rings))
    return c


def _navigation(acts, policy_cfg):
    f = acts.NavigationPolicyFactory.make().add(acts.TryAllNavigationPolicy, _portals_only(acts))
    if policy_cfg is None:
        return acts.NavigationPolicyFactory.make().add(acts.TryAllNavigationPolicy)
    return f.add(acts.SurfaceArrayNavigationPolicy, policy_cfg)


def _portals_only(acts):
    c = acts.TryAllNavigationPolicy.Config()
    c.portals = True
    c.sensitives = False
    return c


_SUBDETECTORS = (
    ("pixel", "Pixel", L.PIXEL_VOLUMES),
    ("short_strip", "ShortStrip", L.SHORT_STRIP_VOLUMES),
    ("long_strip", "LongStrip", L.LONG_STRIP_VOLUMES),
)


def build_odd_geometry(logLevel=None, envelope=1.0, layers=None) -> OddGeometry:
    """The ODD tracker as an ``acts.TrackingGeometry`` with the ODD's ids (``layers``:
    other sensitive layers in the ODD's volumes, e.g.
    acts_hough.detectors.odd.moved.moved_layers; None: the ODD's)."""
    import acts
    import acts.json as acts_json

    level = logLevel if logLevel is not None else acts.logging.WARNING
    t0 = time.perf_counter()
    made = _Made([], [], {}, L.LAYERS if layers is None else tuple(layers))
    cfg = acts.Blueprint.Config()
    cfg.envelope = acts.ExtentEnvelope(r=[0, 10], z=[10, 10])
    root = acts.Blueprint(cfg)
    det = root.addCylinderContainer("Detector", acts.AxisDirection.AxisR)
    envelopes = (acts.ExtentEnvelope(r=[envelope, envelope], z=[envelope, envelope]),
                 acts.ExtentEnvelope(r=[envelope, envelope], z=[envelope, envelope]))

    with tempfile.TemporaryDirectory(prefix="acts_hough_odd_") as tmp:
        # beam line: a volume around the origin (Fatras needs a start volume) with the pipe
        bp = det.addCylinderContainer("BeamLine", acts.AxisDirection.AxisR)
        pipe = _read_passive(acts_json, tmp, "beampipe", _cylinder_json(L.BEAM_PIPE))
        made.passives.extend(pipe)
        inner = bp.addStaticVolume(
            acts.Transform3.Identity(), acts.CylinderVolumeBounds(0.0, 22.0, L.BEAM_PIPE.half_length), "BeamLineInner"
        )
        del inner
        _add_passive_layer(acts, bp, "BeamPipe", pipe)

        for key, name, vids in _SUBDETECTORS:
            sub = det.addCylinderContainer(name, acts.AxisDirection.AxisZ)
            for vid, side in zip(vids, ("NegativeEndcap", "Barrel", "PositiveEndcap"), strict=True):
                _add_volume(acts, acts_json, tmp, sub, name, vid, side, envelopes, made)
            if key == "pixel":
                # pixel support tube: its own thin volume between the pixels and the strips
                pst = _read_passive(acts_json, tmp, "pst", _cylinder_json(L.PST))
                made.passives.extend(pst)
                _add_passive_layer(acts, det, "PST", pst)

        gctx = acts.GeometryContext.dangerouslyDefaultConstruct()
        tg = root.construct(options=acts.BlueprintOptions(), gctx=gctx, level=level)
    return OddGeometry(tg, made.elements, made.passives, made.modules, time.perf_counter() - t0, blueprint=root)


@dataclass
class _Made:
    """What the build collects: detector elements, passive surfaces, modules by layer."""

    elements: list
    passives: list
    modules: dict
    layers: tuple  # the sensitive layers to build


def _add_passive_layer(acts, container, name, surfaces):
    """A cylinder layer of passive surfaces (beam pipe, support tube)."""
    lyr = container.addLayer(name)
    lyr.surfaces = surfaces
    lyr.layerType = acts.LayerBlueprintNode.LayerType.Cylinder
    lyr.envelope = acts.ExtentEnvelope(r=[0.5, 0.5], z=[0, 0])
    lyr.navigationPolicyFactory = _navigation(acts, None)


def _add_volume(acts, acts_json, tmp, sub, name, vid, side, envelopes, made: _Made):
    """Volume ``vid`` (a barrel or an end-cap of a sub-detector) with its sensitive
    layers and passive end-plates, ordered by layer id."""
    g = sub.withGeometryIdentifier()
    g.setAllVolumeIdsTo(vid)
    barrel = side == "Barrel"
    cont = g.addCylinderContainer(
        f"{name}{side}", acts.AxisDirection.AxisR if barrel else acts.AxisDirection.AxisZ
    )
    entries_by_layer = []
    for lay in sorted((l_ for l_ in made.layers if l_.volume_id == vid), key=lambda l_: l_.layer_id):
        mods = layer_modules(lay)
        els = _read_elements(
            acts_json, tmp, f"v{vid}_l{lay.layer_id}", [_module_json(m) for m in mods],
            lay.sensor_thickness,
        )
        made.elements.extend(els)
        made.modules[(vid, lay.layer_id)] = mods
        entries_by_layer.append((lay.layer_id, lay, [e.surface() for e in els]))
    for pd in L.PIXEL_ENDPLATES:
        if pd.volume_id == vid:
            srf = _read_passive(acts_json, tmp, pd.name, _disc_json(pd))
            made.passives.extend(srf)
            entries_by_layer.append((pd.layer_id, pd, srf))
    entries_by_layer.sort(key=lambda t: t[0])
    env, disc_env = envelopes
    for lid, lay, surfs in entries_by_layer:
        gl = cont.withGeometryIdentifier()
        gl.setLayerIdTo(lid)
        layer = gl.addLayer(f"{name}{side}_L{lid}")
        layer.surfaces = surfs
        if barrel:
            layer.layerType = acts.LayerBlueprintNode.LayerType.Cylinder
            layer.envelope = env
            layer.navigationPolicyFactory = _navigation(acts, _barrel_policy(acts, lay))
        else:
            layer.layerType = acts.LayerBlueprintNode.LayerType.Disc
            layer.envelope = disc_env
            policy = _disc_policy(acts, lay) if isinstance(lay, L.EndcapLayer) else None
            layer.navigationPolicyFactory = _navigation(acts, policy)
