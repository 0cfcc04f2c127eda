"""The Open Data Detector (ODD) silicon tracker: the project's own description.

The numbers come from the ODD's XML and factory code as collected in the project's
ODD geometry table (``odd_tracker_geometry.json`` of the shared data, schema 1, ODD
commit b2e95fc); they are copied here so that the package never reads it at run
time. ``scripts/validate_odd.py --check-table`` compares the two.

Units: mm, rad, T; material thickness as a fraction of a radiation length at normal
incidence.

Ids are those of ACTS's Gen1 DD4hep build of the ODD (what ColliderML Release 1 and
the paper used): volumes 16/17/18 pixel (-z end-cap, barrel, +z end-cap), 23/24/25
short strips, 28/29/30 long strips; sensitive layers have even ids 2, 4, ... by
increasing r (barrels) or increasing z (end-caps, negative ones included); the
passive pixel end-plates are layer 2 of volume 16 and layer 16 of volume 18.

Barrel layers: ``n_staves`` staves at ``r`` (the stave's nominal radius), stave k at
phi = phi0 + k * 2 pi / n_staves, each rotated by ``tilt`` about its own axis (the
normal of its modules points along phi + tilt), with ``n_modules_z`` modules of
``width`` x ``length`` separated by ``module_gap_z``. Each module has one sensor per
entry of ``sensors``: (offset along the module normal, stereo rotation about it).

End-cap layers: rings of trapezoidal modules (half-widths ``hx_inner``/``hx_outer``
at the inner/outer radius, radial half-length ``hy``) centred at ``r_centre``,
module m at phi = phi0 + m * 2 pi / n_phi; the modules of a ring alternate between
the z planes of ``z_planes`` (one plane per module parity, or, for the double-sided
long strips, a pair of sensor planes per parity, with the stereo angles in order).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

#: field of ODD tags up to v5.0.0 and of ACTS's examples (the paper)
BFIELD_DEFAULT_T = 2.0
#: field of ODD HEAD (b2e95fc) and of the ColliderML Release 1 data
BFIELD_COLLIDERML_T = 3.0

PIXEL_VOLUMES = (16, 17, 18)
SHORT_STRIP_VOLUMES = (23, 24, 25)
LONG_STRIP_VOLUMES = (28, 29, 30)
VOLUMES = {"pixel": PIXEL_VOLUMES, "short_strip": SHORT_STRIP_VOLUMES, "long_strip": LONG_STRIP_VOLUMES}
VOLUME_NAMES = {
    16: "PixelNegativeEndcap", 17: "PixelBarrel", 18: "PixelPositiveEndcap",
    23: "ShortStripNegativeEndcap", 24: "ShortStripBarrel", 25: "ShortStripPositiveEndcap",
    28: "LongStripNegativeEndcap", 29: "LongStripBarrel", 30: "LongStripPositiveEndcap",
}

#: silicon (X0 mm, L0 mm, A, Z, molar density mol/mm^3): real density, 2.33 g/cm^3
SILICON = (93.7, 465.2, 28.0855, 14.0, 8.293e-5)
#: beryllium, carbon fibre (1.5 g/cm^3) and aluminium, for passive material
BERYLLIUM = (352.8, 421.0, 9.012, 4.0, 2.050e-4)
CARBON_FIBER = (280.8, 570.0, 12.011, 6.0, 1.249e-4)
ALUMINIUM = (89.0, 397.0, 26.98, 13.0, 1.0e-4)

#: Pixel end-cap ring 1: the ODD XML (and the table) say r = 144 mm, but the real
#: ColliderML hits on that ring's z planes span r = 105-172 mm (radially -39..+28 mm
#: about 144 for a 34 mm half-length module): with 144 mm, 3-5 % of the pixel end-cap
#: hits fall 1-5 mm inside the ring's inner edge; with 139 mm all of them land on a
#: module (scripts/validate_odd.py). The one deliberate deviation from the table.
PIXEL_RING1_R_CENTRE_TABLE = 144.0
PIXEL_RING1_R_CENTRE = 139.0


@dataclass(frozen=True)
class BarrelLayer:
    volume_id: int
    layer_id: int
    subdetector: str
    r: float
    half_z: float
    n_staves: int
    n_modules_z: int
    module_gap_z: float
    tilt: float
    phi0: float
    width: float
    length: float
    sensors: tuple  # ((offset along normal, stereo angle), ...)
    sensor_thickness: float
    x0: float  # layer material, area-averaged over the layer (includes z-dependent cables)
    x0_at_z0: float  # the same near z = 0 (what a track at eta = 0 sees)
    envelope: tuple  # DD4hep layer volume: rmin, rmax, half_z
    r_sensor: tuple  # radial span of the sensors: min, max
    n_surfaces: int
    resolution: tuple  # Gaussian smearing: local0, local1 (None: 1D)
    measurement_dim: int

    kind = "barrel"

    @property
    def module_z(self) -> tuple:
        """Centres of the modules along a stave."""
        pitch = self.length + self.module_gap_z
        z0 = -self.half_z + 0.5 * self.length
        return tuple(z0 + j * pitch for j in range(self.n_modules_z))

    @property
    def coverage(self) -> float:
        """Sensor area over the layer's cylinder area (mean crossings per radial ray)."""
        r_mean = 0.5 * sum(self.r_sensor)
        return self.n_staves * self.width / (2 * math.pi * r_mean) * (
            self.n_modules_z * self.length / (2 * self.half_z)
        )


@dataclass(frozen=True)
class Ring:
    r_centre: float
    n_phi: int
    phi0: float
    hx_inner: float
    hx_outer: float
    hy: float
    stereo: tuple
    z_planes: tuple
    coverage: float
    extra_id: int

    @property
    def sensors_per_module(self) -> int:
        return len(self.stereo)


@dataclass(frozen=True)
class EndcapLayer:
    volume_id: int
    layer_id: int
    subdetector: str
    z: float
    rmin: float
    rmax: float
    sensor_z: tuple
    sensor_thickness: float
    x0: float
    envelope: tuple  # DD4hep layer volume: rmin, rmax, half thickness in z
    n_surfaces: int
    resolution: tuple
    measurement_dim: int
    rings: tuple

    kind = "endcap"


@dataclass(frozen=True)
class PassiveCylinder:
    name: str
    r: float
    half_length: float
    thickness: float
    x0: float
    material: tuple


@dataclass(frozen=True)
class PassiveDisc:
    name: str
    volume_id: int
    layer_id: int
    z: float
    rmin: float
    rmax: float
    thickness: float
    x0: float
    material: tuple


BARRELS = (
    BarrelLayer(17, 2, 'Pixel', r=34.0, half_z=507.25, n_staves=16, n_modules_z=14, module_gap_z=0.5, tilt=0.12, phi0=0.0, width=16.8, length=72.0, sensors=((-1.8, 0.0),), sensor_thickness=0.125, x0=0.0166, x0_at_z0=0.0124, envelope=(28.0, 39.0, 527.25), r_sensor=(31.956, 34.302), n_surfaces=224, resolution=(0.015, 0.015), measurement_dim=2),
    BarrelLayer(17, 4, 'Pixel', r=70.0, half_z=507.25, n_staves=32, n_modules_z=14, module_gap_z=0.5, tilt=0.12, phi0=0.0, width=16.8, length=72.0, sensors=((-1.8, 0.0),), sensor_thickness=0.125, x0=0.0163, x0_at_z0=0.0123, envelope=(65.0, 77.0, 527.25), r_sensor=(67.697, 69.745), n_surfaces=448, resolution=(0.015, 0.015), measurement_dim=2),
    BarrelLayer(17, 6, 'Pixel', r=116.0, half_z=507.25, n_staves=52, n_modules_z=14, module_gap_z=0.5, tilt=0.12, phi0=0.0, width=16.8, length=72.0, sensors=((-1.8, 0.0),), sensor_thickness=0.125, x0=0.0161, x0_at_z0=0.0122, envelope=(100.0, 126.0, 527.25), r_sensor=(113.498, 115.536), n_surfaces=728, resolution=(0.015, 0.015), measurement_dim=2),
    BarrelLayer(17, 8, 'Pixel', r=172.0, half_z=507.25, n_staves=78, n_modules_z=14, module_gap_z=0.5, tilt=0.12, phi0=0.0, width=16.8, length=72.0, sensors=((-1.8, 0.0),), sensor_thickness=0.125, x0=0.0162, x0_at_z0=0.0122, envelope=(160.0, 182.0, 527.25), r_sensor=(169.402, 171.432), n_surfaces=1092, resolution=(0.015, 0.015), measurement_dim=2),
    BarrelLayer(24, 2, 'ShortStrip', r=260.0, half_z=1139.0, n_staves=40, n_modules_z=21, module_gap_z=0.5, tilt=-0.15, phi0=0.0, width=48.0, length=108.0, sensors=((0.0, 0.0),), sensor_thickness=0.2, x0=0.02, x0_at_z0=0.0159, envelope=(240.0, 280.0, 1159.25), r_sensor=(257.509, 264.653), n_surfaces=840, resolution=(0.043, 1.2), measurement_dim=2),
    BarrelLayer(24, 4, 'ShortStrip', r=360.0, half_z=1139.0, n_staves=56, n_modules_z=21, module_gap_z=0.5, tilt=-0.15, phi0=0.0, width=48.0, length=108.0, sensors=((0.0, 0.0),), sensor_thickness=0.2, x0=0.0202, x0_at_z0=0.016, envelope=(340.0, 380.0, 1159.25), r_sensor=(357.203, 364.36), n_surfaces=1176, resolution=(0.043, 1.2), measurement_dim=2),
    BarrelLayer(24, 6, 'ShortStrip', r=500.0, half_z=1139.0, n_staves=78, n_modules_z=21, module_gap_z=0.5, tilt=-0.15, phi0=0.0, width=48.0, length=108.0, sensors=((0.0, 0.0),), sensor_thickness=0.2, x0=0.0202, x0_at_z0=0.016, envelope=(480.0, 520.0, 1159.25), r_sensor=(496.98, 504.145), n_surfaces=1638, resolution=(0.043, 1.2), measurement_dim=2),
    BarrelLayer(24, 8, 'ShortStrip', r=660.0, half_z=1139.0, n_staves=102, n_modules_z=21, module_gap_z=0.5, tilt=-0.15, phi0=0.0, width=48.0, length=108.0, sensors=((0.0, 0.0),), sensor_thickness=0.2, x0=0.0201, x0_at_z0=0.0159, envelope=(640.0, 680.0, 1159.25), r_sensor=(656.842, 664.011), n_surfaces=2142, resolution=(0.043, 1.2), measurement_dim=2),
    BarrelLayer(29, 2, 'LongStrip', r=820.0, half_z=1139.0, n_staves=60, n_modules_z=21, module_gap_z=0.5, tilt=-0.15, phi0=0.0, width=96.0, length=108.0, sensors=((-3.31, 0.04), (3.3, 0.0)), sensor_thickness=0.25, x0=0.04, x0_at_z0=0.0287, envelope=(810.0, 840.0, 1159.25), r_sensor=(810.915, 831.763), n_surfaces=2520, resolution=(0.072, None), measurement_dim=1),
    BarrelLayer(29, 4, 'LongStrip', r=1020.0, half_z=1139.0, n_staves=80, n_modules_z=21, module_gap_z=0.5, tilt=-0.15, phi0=0.0, width=96.0, length=108.0, sensors=((-3.31, 0.04), (3.3, 0.0)), sensor_thickness=0.25, x0=0.0422, x0_at_z0=0.0307, envelope=(1010.0, 1040.0, 1159.25), r_sensor=(1010.646, 1031.506), n_surfaces=3360, resolution=(0.072, None), measurement_dim=1),
)

ENDCAPS = (
    EndcapLayer(16, 4, 'Pixel', z=-1520.0, rmin=42.0, rmax=178.0, sensor_z=(-1523.8, -1515.6), sensor_thickness=0.125, x0=0.0189, envelope=(28.0, 186.0, 20.0), n_surfaces=60, resolution=(0.015, 0.015), measurement_dim=2, rings=(
        Ring(r_centre=76.0, n_phi=24, phi0=0.0, hx_inner=8.5, hx_outer=14.5, hy=34.0, stereo=(0.0,), z_planes=(-1516.8, -1515.6), coverage=1.156, extra_id=1),
        Ring(r_centre=PIXEL_RING1_R_CENTRE, n_phi=36, phi0=0.0, hx_inner=10.5, hx_outer=16.5, hy=34.0, stereo=(0.0,), z_planes=(-1523.8, -1522.6), coverage=1.074, extra_id=2),
    )),
    EndcapLayer(16, 6, 'Pixel', z=-1320.0, rmin=42.0, rmax=178.0, sensor_z=(-1323.8, -1315.6), sensor_thickness=0.125, x0=0.0189, envelope=(28.0, 186.0, 20.0), n_surfaces=60, resolution=(0.015, 0.015), measurement_dim=2, rings=(
        Ring(r_centre=76.0, n_phi=24, phi0=0.0, hx_inner=8.5, hx_outer=14.5, hy=34.0, stereo=(0.0,), z_planes=(-1316.8, -1315.6), coverage=1.156, extra_id=1),
        Ring(r_centre=PIXEL_RING1_R_CENTRE, n_phi=36, phi0=0.0, hx_inner=10.5, hx_outer=16.5, hy=34.0, stereo=(0.0,), z_planes=(-1323.8, -1322.6), coverage=1.074, extra_id=2),
    )),
    EndcapLayer(16, 8, 'Pixel', z=-1120.0, rmin=42.0, rmax=178.0, sensor_z=(-1123.8, -1115.6), sensor_thickness=0.125, x0=0.0189, envelope=(28.0, 186.0, 20.0), n_surfaces=60, resolution=(0.015, 0.015), measurement_dim=2, rings=(
        Ring(r_centre=76.0, n_phi=24, phi0=0.0, hx_inner=8.5, hx_outer=14.5, hy=34.0, stereo=(0.0,), z_planes=(-1116.8, -1115.6), coverage=1.156, extra_id=1),
        Ring(r_centre=PIXEL_RING1_R_CENTRE, n_phi=36, phi0=0.0, hx_inner=10.5, hx_outer=16.5, hy=34.0, stereo=(0.0,), z_planes=(-1123.8, -1122.6), coverage=1.074, extra_id=2),
    )),
    EndcapLayer(16, 10, 'Pixel', z=-980.0, rmin=42.0, rmax=178.0, sensor_z=(-983.8, -975.6), sensor_thickness=0.125, x0=0.0189, envelope=(28.0, 186.0, 20.0), n_surfaces=60, resolution=(0.015, 0.015), measurement_dim=2, rings=(
        Ring(r_centre=76.0, n_phi=24, phi0=0.0, hx_inner=8.5, hx_outer=14.5, hy=34.0, stereo=(0.0,), z_planes=(-976.8, -975.6), coverage=1.156, extra_id=1),
        Ring(r_centre=PIXEL_RING1_R_CENTRE, n_phi=36, phi0=0.0, hx_inner=10.5, hx_outer=16.5, hy=34.0, stereo=(0.0,), z_planes=(-983.8, -982.6), coverage=1.074, extra_id=2),
    )),
    EndcapLayer(16, 12, 'Pixel', z=-840.0, rmin=42.0, rmax=178.0, sensor_z=(-843.8, -835.6), sensor_thickness=0.125, x0=0.0189, envelope=(28.0, 186.0, 20.0), n_surfaces=60, resolution=(0.015, 0.015), measurement_dim=2, rings=(
        Ring(r_centre=76.0, n_phi=24, phi0=0.0, hx_inner=8.5, hx_outer=14.5, hy=34.0, stereo=(0.0,), z_planes=(-836.8, -835.6), coverage=1.156, extra_id=1),
        Ring(r_centre=PIXEL_RING1_R_CENTRE, n_phi=36, phi0=0.0, hx_inner=10.5, hx_outer=16.5, hy=34.0, stereo=(0.0,), z_planes=(-843.8, -842.6), coverage=1.074, extra_id=2),
    )),
    EndcapLayer(16, 14, 'Pixel', z=-720.0, rmin=42.0, rmax=178.0, sensor_z=(-723.8, -715.6), sensor_thickness=0.125, x0=0.0189, envelope=(28.0, 186.0, 20.0), n_surfaces=60, resolution=(0.015, 0.015), measurement_dim=2, rings=(
        Ring(r_centre=76.0, n_phi=24, phi0=0.0, hx_inner=8.5, hx_outer=14.5, hy=34.0, stereo=(0.0,), z_planes=(-716.8, -715.6), coverage=1.156, extra_id=1),
        Ring(r_centre=PIXEL_RING1_R_CENTRE, n_phi=36, phi0=0.0, hx_inner=10.5, hx_outer=16.5, hy=34.0, stereo=(0.0,), z_planes=(-723.8, -722.6), coverage=1.074, extra_id=2),
    )),
    EndcapLayer(16, 16, 'Pixel', z=-620.0, rmin=42.0, rmax=178.0, sensor_z=(-623.8, -615.6), sensor_thickness=0.125, x0=0.0189, envelope=(28.0, 186.0, 20.0), n_surfaces=60, resolution=(0.015, 0.015), measurement_dim=2, rings=(
        Ring(r_centre=76.0, n_phi=24, phi0=0.0, hx_inner=8.5, hx_outer=14.5, hy=34.0, stereo=(0.0,), z_planes=(-616.8, -615.6), coverage=1.156, extra_id=1),
        Ring(r_centre=PIXEL_RING1_R_CENTRE, n_phi=36, phi0=0.0, hx_inner=10.5, hx_outer=16.5, hy=34.0, stereo=(0.0,), z_planes=(-623.8, -622.6), coverage=1.074, extra_id=2),
    )),
    EndcapLayer(18, 2, 'Pixel', z=620.0, rmin=42.0, rmax=178.0, sensor_z=(615.6, 623.8), sensor_thickness=0.125, x0=0.0189, envelope=(28.0, 186.0, 20.0), n_surfaces=60, resolution=(0.015, 0.015), measurement_dim=2, rings=(
        Ring(r_centre=76.0, n_phi=24, phi0=0.0, hx_inner=8.5, hx_outer=14.5, hy=34.0, stereo=(0.0,), z_planes=(615.6, 616.8), coverage=1.156, extra_id=1),
        Ring(r_centre=PIXEL_RING1_R_CENTRE, n_phi=36, phi0=0.0, hx_inner=10.5, hx_outer=16.5, hy=34.0, stereo=(0.0,), z_planes=(622.6, 623.8), coverage=1.074, extra_id=2),
    )),
    EndcapLayer(18, 4, 'Pixel', z=720.0, rmin=42.0, rmax=178.0, sensor_z=(715.6, 723.8), sensor_thickness=0.125, x0=0.0189, envelope=(28.0, 186.0, 20.0), n_surfaces=60, resolution=(0.015, 0.015), measurement_dim=2, rings=(
        Ring(r_centre=76.0, n_phi=24, phi0=0.0, hx_inner=8.5, hx_outer=14.5, hy=34.0, stereo=(0.0,), z_planes=(715.6, 716.8), coverage=1.156, extra_id=1),
        Ring(r_centre=PIXEL_RING1_R_CENTRE, n_phi=36, phi0=0.0, hx_inner=10.5, hx_outer=16.5, hy=34.0, stereo=(0.0,), z_planes=(722.6, 723.8), coverage=1.074, extra_id=2),
    )),
    EndcapLayer(18, 6, 'Pixel', z=840.0, rmin=42.0, rmax=178.0, sensor_z=(835.6, 843.8), sensor_thickness=0.125, x0=0.0189, envelope=(28.0, 186.0, 20.0), n_surfaces=60, resolution=(0.015, 0.015), measurement_dim=2, rings=(
        Ring(r_centre=76.0, n_phi=24, phi0=0.0, hx_inner=8.5, hx_outer=14.5, hy=34.0, stereo=(0.0,), z_planes=(835.6, 836.8), coverage=1.156, extra_id=1),
        Ring(r_centre=PIXEL_RING1_R_CENTRE, n_phi=36, phi0=0.0, hx_inner=10.5, hx_outer=16.5, hy=34.0, stereo=(0.0,), z_planes=(842.6, 843.8), coverage=1.074, extra_id=2),
    )),
    EndcapLayer(18, 8, 'Pixel', z=980.0, rmin=42.0, rmax=178.0, sensor_z=(975.6, 983.8), sensor_thickness=0.125, x0=0.0189, envelope=(28.0, 186.0, 20.0), n_surfaces=60, resolution=(0.015, 0.015), measurement_dim=2, rings=(
        Ring(r_centre=76.0, n_phi=24, phi0=0.0, hx_inner=8.5, hx_outer=14.5, hy=34.0, stereo=(0.0,), z_planes=(975.6, 976.8), coverage=1.156, extra_id=1),
        Ring(r_centre=PIXEL_RING1_R_CENTRE, n_phi=36, phi0=0.0, hx_inner=10.5, hx_outer=16.5, hy=34.0, stereo=(0.0,), z_planes=(982.6, 983.8), coverage=1.074, extra_id=2),
    )),
    EndcapLayer(18, 10, 'Pixel', z=1120.0, rmin=42.0, rmax=178.0, sensor_z=(1115.6, 1123.8), sensor_thickness=0.125, x0=0.0189, envelope=(28.0, 186.0, 20.0), n_surfaces=60, resolution=(0.015, 0.015), measurement_dim=2, rings=(
        Ring(r_centre=76.0, n_phi=24, phi0=0.0, hx_inner=8.5, hx_outer=14.5, hy=34.0, stereo=(0.0,), z_planes=(1115.6, 1116.8), coverage=1.156, extra_id=1),
        Ring(r_centre=PIXEL_RING1_R_CENTRE, n_phi=36, phi0=0.0, hx_inner=10.5, hx_outer=16.5, hy=34.0, stereo=(0.0,), z_planes=(1122.6, 1123.8), coverage=1.074, extra_id=2),
    )),
    EndcapLayer(18, 12, 'Pixel', z=1320.0, rmin=42.0, rmax=178.0, sensor_z=(1315.6, 1323.8), sensor_thickness=0.125, x0=0.0189, envelope=(28.0, 186.0, 20.0), n_surfaces=60, resolution=(0.015, 0.015), measurement_dim=2, rings=(
        Ring(r_centre=76.0, n_phi=24, phi0=0.0, hx_inner=8.5, hx_outer=14.5, hy=34.0, stereo=(0.0,), z_planes=(1315.6, 1316.8), coverage=1.156, extra_id=1),
        Ring(r_centre=PIXEL_RING1_R_CENTRE, n_phi=36, phi0=0.0, hx_inner=10.5, hx_outer=16.5, hy=34.0, stereo=(0.0,), z_planes=(1322.6, 1323.8), coverage=1.074, extra_id=2),
    )),
    EndcapLayer(18, 14, 'Pixel', z=1520.0, rmin=42.0, rmax=178.0, sensor_z=(1515.6, 1523.8), sensor_thickness=0.125, x0=0.0189, envelope=(28.0, 186.0, 20.0), n_surfaces=60, resolution=(0.015, 0.015), measurement_dim=2, rings=(
        Ring(r_centre=76.0, n_phi=24, phi0=0.0, hx_inner=8.5, hx_outer=14.5, hy=34.0, stereo=(0.0,), z_planes=(1515.6, 1516.8), coverage=1.156, extra_id=1),
        Ring(r_centre=PIXEL_RING1_R_CENTRE, n_phi=36, phi0=0.0, hx_inner=10.5, hx_outer=16.5, hy=34.0, stereo=(0.0,), z_planes=(1522.6, 1523.8), coverage=1.074, extra_id=2),
    )),
    EndcapLayer(23, 2, 'ShortStrip', z=-2950.0, rmin=240.0, rmax=700.0, sensor_z=(-2957.5, -2942.5), sensor_thickness=0.25, x0=0.0116, envelope=(210.0, 715.0, 50.0), n_surfaces=126, resolution=(0.043, 1.2), measurement_dim=2, rings=(
        Ring(r_centre=318.0, n_phi=42, phi0=0.0, hx_inner=18.4, hx_outer=32.2, hy=78.0, stereo=(0.0,), z_planes=(-2947.5, -2942.5), coverage=1.064, extra_id=1),
        Ring(r_centre=470.0, n_phi=42, phi0=0.0748, hx_inner=30.2, hx_outer=44.0, hy=78.0, stereo=(0.0,), z_planes=(-2957.5, -2952.5), coverage=1.055, extra_id=2),
        Ring(r_centre=622.0, n_phi=42, phi0=0.0, hx_inner=40.8, hx_outer=56.4, hy=78.0, stereo=(0.0,), z_planes=(-2947.5, -2942.5), coverage=1.045, extra_id=3),
    )),
    EndcapLayer(23, 4, 'ShortStrip', z=-2550.0, rmin=240.0, rmax=700.0, sensor_z=(-2557.5, -2542.5), sensor_thickness=0.25, x0=0.0116, envelope=(210.0, 715.0, 50.0), n_surfaces=126, resolution=(0.043, 1.2), measurement_dim=2, rings=(
        Ring(r_centre=318.0, n_phi=42, phi0=0.0, hx_inner=18.4, hx_outer=32.2, hy=78.0, stereo=(0.0,), z_planes=(-2547.5, -2542.5), coverage=1.064, extra_id=1),
        Ring(r_centre=470.0, n_phi=42, phi0=0.0748, hx_inner=30.2, hx_outer=44.0, hy=78.0, stereo=(0.0,), z_planes=(-2557.5, -2552.5), coverage=1.055, extra_id=2),
        Ring(r_centre=622.0, n_phi=42, phi0=0.0, hx_inner=40.8, hx_outer=56.4, hy=78.0, stereo=(0.0,), z_planes=(-2547.5, -2542.5), coverage=1.045, extra_id=3),
    )),
    EndcapLayer(23, 6, 'ShortStrip', z=-2200.0, rmin=240.0, rmax=700.0, sensor_z=(-2207.5, -2192.5), sensor_thickness=0.25, x0=0.0116, envelope=(210.0, 715.0, 50.0), n_surfaces=126, resolution=(0.043, 1.2), measurement_dim=2, rings=(
        Ring(r_centre=318.0, n_phi=42, phi0=0.0, hx_inner=18.4, hx_outer=32.2, hy=78.0, stereo=(0.0,), z_planes=(-2197.5, -2192.5), coverage=1.064, extra_id=1),
        Ring(r_centre=470.0, n_phi=42, phi0=0.0748, hx_inner=30.2, hx_outer=44.0, hy=78.0, stereo=(0.0,), z_planes=(-2207.5, -2202.5), coverage=1.055, extra_id=2),
        Ring(r_centre=622.0, n_phi=42, phi0=0.0, hx_inner=40.8, hx_outer=56.4, hy=78.0, stereo=(0.0,), z_planes=(-2197.5, -2192.5), coverage=1.045, extra_id=3),
    )),
    EndcapLayer(23, 8, 'ShortStrip', z=-1850.0, rmin=240.0, rmax=700.0, sensor_z=(-1857.5, -1842.5), sensor_thickness=0.25, x0=0.0116, envelope=(210.0, 715.0, 50.0), n_surfaces=126, resolution=(0.043, 1.2), measurement_dim=2, rings=(
        Ring(r_centre=318.0, n_phi=42, phi0=0.0, hx_inner=18.4, hx_outer=32.2, hy=78.0, stereo=(0.0,), z_planes=(-1847.5, -1842.5), coverage=1.064, extra_id=1),
        Ring(r_centre=470.0, n_phi=42, phi0=0.0748, hx_inner=30.2, hx_outer=44.0, hy=78.0, stereo=(0.0,), z_planes=(-1857.5, -1852.5), coverage=1.055, extra_id=2),
        Ring(r_centre=622.0, n_phi=42, phi0=0.0, hx_inner=40.8, hx_outer=56.4, hy=78.0, stereo=(0.0,), z_planes=(-1847.5, -1842.5), coverage=1.045, extra_id=3),
    )),
    EndcapLayer(23, 10, 'ShortStrip', z=-1550.0, rmin=240.0, rmax=700.0, sensor_z=(-1557.5, -1542.5), sensor_thickness=0.25, x0=0.0116, envelope=(210.0, 715.0, 50.0), n_surfaces=126, resolution=(0.043, 1.2), measurement_dim=2, rings=(
        Ring(r_centre=318.0, n_phi=42, phi0=0.0, hx_inner=18.4, hx_outer=32.2, hy=78.0, stereo=(0.0,), z_planes=(-1547.5, -1542.5), coverage=1.064, extra_id=1),
        Ring(r_centre=470.0, n_phi=42, phi0=0.0748, hx_inner=30.2, hx_outer=44.0, hy=78.0, stereo=(0.0,), z_planes=(-1557.5, -1552.5), coverage=1.055, extra_id=2),
        Ring(r_centre=622.0, n_phi=42, phi0=0.0, hx_inner=40.8, hx_outer=56.4, hy=78.0, stereo=(0.0,), z_planes=(-1547.5, -1542.5), coverage=1.045, extra_id=3),
    )),
    EndcapLayer(23, 12, 'ShortStrip', z=-1300.0, rmin=240.0, rmax=700.0, sensor_z=(-1307.5, -1292.5), sensor_thickness=0.25, x0=0.0116, envelope=(210.0, 715.0, 50.0), n_surfaces=126, resolution=(0.043, 1.2), measurement_dim=2, rings=(
        Ring(r_centre=318.0, n_phi=42, phi0=0.0, hx_inner=18.4, hx_outer=32.2, hy=78.0, stereo=(0.0,), z_planes=(-1297.5, -1292.5), coverage=1.064, extra_id=1),
        Ring(r_centre=470.0, n_phi=42, phi0=0.0748, hx_inner=30.2, hx_outer=44.0, hy=78.0, stereo=(0.0,), z_planes=(-1307.5, -1302.5), coverage=1.055, extra_id=2),
        Ring(r_centre=622.0, n_phi=42, phi0=0.0, hx_inner=40.8, hx_outer=56.4, hy=78.0, stereo=(0.0,), z_planes=(-1297.5, -1292.5), coverage=1.045, extra_id=3),
    )),
    EndcapLayer(25, 2, 'ShortStrip', z=1300.0, rmin=240.0, rmax=700.0, sensor_z=(1292.5, 1307.5), sensor_thickness=0.25, x0=0.0116, envelope=(210.0, 715.0, 50.0), n_surfaces=126, resolution=(0.043, 1.2), measurement_dim=2, rings=(
        Ring(r_centre=318.0, n_phi=42, phi0=0.0, hx_inner=18.4, hx_outer=32.2, hy=78.0, stereo=(0.0,), z_planes=(1292.5, 1297.5), coverage=1.064, extra_id=1),
        Ring(r_centre=470.0, n_phi=42, phi0=0.0748, hx_inner=30.2, hx_outer=44.0, hy=78.0, stereo=(0.0,), z_planes=(1302.5, 1307.5), coverage=1.055, extra_id=2),
        Ring(r_centre=622.0, n_phi=42, phi0=0.0, hx_inner=40.8, hx_outer=56.4, hy=78.0, stereo=(0.0,), z_planes=(1292.5, 1297.5), coverage=1.045, extra_id=3),
    )),
    EndcapLayer(25, 4, 'ShortStrip', z=1550.0, rmin=240.0, rmax=700.0, sensor_z=(1542.5, 1557.5), sensor_thickness=0.25, x0=0.0116, envelope=(210.0, 715.0, 50.0), n_surfaces=126, resolution=(0.043, 1.2), measurement_dim=2, rings=(
        Ring(r_centre=318.0, n_phi=42, phi0=0.0, hx_inner=18.4, hx_outer=32.2, hy=78.0, stereo=(0.0,), z_planes=(1542.5, 1547.5), coverage=1.064, extra_id=1),
        Ring(r_centre=470.0, n_phi=42, phi0=0.0748, hx_inner=30.2, hx_outer=44.0, hy=78.0, stereo=(0.0,), z_planes=(1552.5, 1557.5), coverage=1.055, extra_id=2),
        Ring(r_centre=622.0, n_phi=42, phi0=0.0, hx_inner=40.8, hx_outer=56.4, hy=78.0, stereo=(0.0,), z_planes=(1542.5, 1547.5), coverage=1.045, extra_id=3),
    )),
    EndcapLayer(25, 6, 'ShortStrip', z=1850.0, rmin=240.0, rmax=700.0, sensor_z=(1842.5, 1857.5), sensor_thickness=0.25, x0=0.0116, envelope=(210.0, 715.0, 50.0), n_surfaces=126, resolution=(0.043, 1.2), measurement_dim=2, rings=(
        Ring(r_centre=318.0, n_phi=42, phi0=0.0, hx_inner=18.4, hx_outer=32.2, hy=78.0, stereo=(0.0,), z_planes=(1842.5, 1847.5), coverage=1.064, extra_id=1),
        Ring(r_centre=470.0, n_phi=42, phi0=0.0748, hx_inner=30.2, hx_outer=44.0, hy=78.0, stereo=(0.0,), z_planes=(1852.5, 1857.5), coverage=1.055, extra_id=2),
        Ring(r_centre=622.0, n_phi=42, phi0=0.0, hx_inner=40.8, hx_outer=56.4, hy=78.0, stereo=(0.0,), z_planes=(1842.5, 1847.5), coverage=1.045, extra_id=3),
    )),
    EndcapLayer(25, 8, 'ShortStrip', z=2200.0, rmin=240.0, rmax=700.0, sensor_z=(2192.5, 2207.5), sensor_thickness=0.25, x0=0.0116, envelope=(210.0, 715.0, 50.0), n_surfaces=126, resolution=(0.043, 1.2), measurement_dim=2, rings=(
        Ring(r_centre=318.0, n_phi=42, phi0=0.0, hx_inner=18.4, hx_outer=32.2, hy=78.0, stereo=(0.0,), z_planes=(2192.5, 2197.5), coverage=1.064, extra_id=1),
        Ring(r_centre=470.0, n_phi=42, phi0=0.0748, hx_inner=30.2, hx_outer=44.0, hy=78.0, stereo=(0.0,), z_planes=(2202.5, 2207.5), coverage=1.055, extra_id=2),
        Ring(r_centre=622.0, n_phi=42, phi0=0.0, hx_inner=40.8, hx_outer=56.4, hy=78.0, stereo=(0.0,), z_planes=(2192.5, 2197.5), coverage=1.045, extra_id=3),
    )),
    EndcapLayer(25, 10, 'ShortStrip', z=2550.0, rmin=240.0, rmax=700.0, sensor_z=(2542.5, 2557.5), sensor_thickness=0.25, x0=0.0116, envelope=(210.0, 715.0, 50.0), n_surfaces=126, resolution=(0.043, 1.2), measurement_dim=2, rings=(
        Ring(r_centre=318.0, n_phi=42, phi0=0.0, hx_inner=18.4, hx_outer=32.2, hy=78.0, stereo=(0.0,), z_planes=(2542.5, 2547.5), coverage=1.064, extra_id=1),
        Ring(r_centre=470.0, n_phi=42, phi0=0.0748, hx_inner=30.2, hx_outer=44.0, hy=78.0, stereo=(0.0,), z_planes=(2552.5, 2557.5), coverage=1.055, extra_id=2),
        Ring(r_centre=622.0, n_phi=42, phi0=0.0, hx_inner=40.8, hx_outer=56.4, hy=78.0, stereo=(0.0,), z_planes=(2542.5, 2547.5), coverage=1.045, extra_id=3),
    )),
    EndcapLayer(25, 12, 'ShortStrip', z=2950.0, rmin=240.0, rmax=700.0, sensor_z=(2942.5, 2957.5), sensor_thickness=0.25, x0=0.0116, envelope=(210.0, 715.0, 50.0), n_surfaces=126, resolution=(0.043, 1.2), measurement_dim=2, rings=(
        Ring(r_centre=318.0, n_phi=42, phi0=0.0, hx_inner=18.4, hx_outer=32.2, hy=78.0, stereo=(0.0,), z_planes=(2942.5, 2947.5), coverage=1.064, extra_id=1),
        Ring(r_centre=470.0, n_phi=42, phi0=0.0748, hx_inner=30.2, hx_outer=44.0, hy=78.0, stereo=(0.0,), z_planes=(2952.5, 2957.5), coverage=1.055, extra_id=2),
        Ring(r_centre=622.0, n_phi=42, phi0=0.0, hx_inner=40.8, hx_outer=56.4, hy=78.0, stereo=(0.0,), z_planes=(2942.5, 2947.5), coverage=1.045, extra_id=3),
    )),
    EndcapLayer(28, 2, 'LongStrip', z=-3000.0, rmin=742.0, rmax=1068.0, sensor_z=(-3025.5, -2974.5), sensor_thickness=0.25, x0=0.0278, envelope=(720.0, 1095.0, 100.0), n_surfaces=192, resolution=(0.072, None), measurement_dim=1, rings=(
        Ring(r_centre=820.0, n_phi=48, phi0=0.0, hx_inner=53.2, hx_outer=58.6, hy=78.0, stereo=(-0.02, 0.02), z_planes=(-2995.5, -2990.5, -2979.5, -2974.5), coverage=1.042, extra_id=1),
        Ring(r_centre=990.0, n_phi=48, phi0=0.0, hx_inner=64.6, hx_outer=70.0, hy=78.0, stereo=(-0.02, 0.02), z_planes=(-3025.5, -3020.5, -3009.5, -3004.5), coverage=1.039, extra_id=2),
    )),
    EndcapLayer(28, 4, 'LongStrip', z=-2600.0, rmin=742.0, rmax=1068.0, sensor_z=(-2625.5, -2574.5), sensor_thickness=0.25, x0=0.0278, envelope=(720.0, 1095.0, 100.0), n_surfaces=192, resolution=(0.072, None), measurement_dim=1, rings=(
        Ring(r_centre=820.0, n_phi=48, phi0=0.0, hx_inner=53.2, hx_outer=58.6, hy=78.0, stereo=(-0.02, 0.02), z_planes=(-2595.5, -2590.5, -2579.5, -2574.5), coverage=1.042, extra_id=1),
        Ring(r_centre=990.0, n_phi=48, phi0=0.0, hx_inner=64.6, hx_outer=70.0, hy=78.0, stereo=(-0.02, 0.02), z_planes=(-2625.5, -2620.5, -2609.5, -2604.5), coverage=1.039, extra_id=2),
    )),
    EndcapLayer(28, 6, 'LongStrip', z=-2250.0, rmin=742.0, rmax=1068.0, sensor_z=(-2275.5, -2224.5), sensor_thickness=0.25, x0=0.0278, envelope=(720.0, 1095.0, 100.0), n_surfaces=192, resolution=(0.072, None), measurement_dim=1, rings=(
        Ring(r_centre=820.0, n_phi=48, phi0=0.0, hx_inner=53.2, hx_outer=58.6, hy=78.0, stereo=(-0.02, 0.02), z_planes=(-2245.5, -2240.5, -2229.5, -2224.5), coverage=1.042, extra_id=1),
        Ring(r_centre=990.0, n_phi=48, phi0=0.0, hx_inner=64.6, hx_outer=70.0, hy=78.0, stereo=(-0.02, 0.02), z_planes=(-2275.5, -2270.5, -2259.5, -2254.5), coverage=1.039, extra_id=2),
    )),
    EndcapLayer(28, 8, 'LongStrip', z=-1900.0, rmin=742.0, rmax=1068.0, sensor_z=(-1925.5, -1874.5), sensor_thickness=0.25, x0=0.0278, envelope=(720.0, 1095.0, 100.0), n_surfaces=192, resolution=(0.072, None), measurement_dim=1, rings=(
        Ring(r_centre=820.0, n_phi=48, phi0=0.0, hx_inner=53.2, hx_outer=58.6, hy=78.0, stereo=(-0.02, 0.02), z_planes=(-1895.5, -1890.5, -1879.5, -1874.5), coverage=1.042, extra_id=1),
        Ring(r_centre=990.0, n_phi=48, phi0=0.0, hx_inner=64.6, hx_outer=70.0, hy=78.0, stereo=(-0.02, 0.02), z_planes=(-1925.5, -1920.5, -1909.5, -1904.5), coverage=1.039, extra_id=2),
    )),
    EndcapLayer(28, 10, 'LongStrip', z=-1600.0, rmin=742.0, rmax=1068.0, sensor_z=(-1625.5, -1574.5), sensor_thickness=0.25, x0=0.0278, envelope=(720.0, 1095.0, 100.0), n_surfaces=192, resolution=(0.072, None), measurement_dim=1, rings=(
        Ring(r_centre=820.0, n_phi=48, phi0=0.0, hx_inner=53.2, hx_outer=58.6, hy=78.0, stereo=(-0.02, 0.02), z_planes=(-1595.5, -1590.5, -1579.5, -1574.5), coverage=1.042, extra_id=1),
        Ring(r_centre=990.0, n_phi=48, phi0=0.0, hx_inner=64.6, hx_outer=70.0, hy=78.0, stereo=(-0.02, 0.02), z_planes=(-1625.5, -1620.5, -1609.5, -1604.5), coverage=1.039, extra_id=2),
    )),
    EndcapLayer(28, 12, 'LongStrip', z=-1300.0, rmin=742.0, rmax=1068.0, sensor_z=(-1325.5, -1274.5), sensor_thickness=0.25, x0=0.0278, envelope=(720.0, 1095.0, 100.0), n_surfaces=192, resolution=(0.072, None), measurement_dim=1, rings=(
        Ring(r_centre=820.0, n_phi=48, phi0=0.0, hx_inner=53.2, hx_outer=58.6, hy=78.0, stereo=(-0.02, 0.02), z_planes=(-1295.5, -1290.5, -1279.5, -1274.5), coverage=1.042, extra_id=1),
        Ring(r_centre=990.0, n_phi=48, phi0=0.0, hx_inner=64.6, hx_outer=70.0, hy=78.0, stereo=(-0.02, 0.02), z_planes=(-1325.5, -1320.5, -1309.5, -1304.5), coverage=1.039, extra_id=2),
    )),
    EndcapLayer(30, 2, 'LongStrip', z=1300.0, rmin=742.0, rmax=1068.0, sensor_z=(1274.5, 1325.5), sensor_thickness=0.25, x0=0.0278, envelope=(720.0, 1095.0, 100.0), n_surfaces=192, resolution=(0.072, None), measurement_dim=1, rings=(
        Ring(r_centre=820.0, n_phi=48, phi0=0.0, hx_inner=53.2, hx_outer=58.6, hy=78.0, stereo=(0.02, -0.02), z_planes=(1274.5, 1279.5, 1290.5, 1295.5), coverage=1.042, extra_id=1),
        Ring(r_centre=990.0, n_phi=48, phi0=0.0, hx_inner=64.6, hx_outer=70.0, hy=78.0, stereo=(0.02, -0.02), z_planes=(1304.5, 1309.5, 1320.5, 1325.5), coverage=1.039, extra_id=2),
    )),
    EndcapLayer(30, 4, 'LongStrip', z=1600.0, rmin=742.0, rmax=1068.0, sensor_z=(1574.5, 1625.5), sensor_thickness=0.25, x0=0.0278, envelope=(720.0, 1095.0, 100.0), n_surfaces=192, resolution=(0.072, None), measurement_dim=1, rings=(
        Ring(r_centre=820.0, n_phi=48, phi0=0.0, hx_inner=53.2, hx_outer=58.6, hy=78.0, stereo=(0.02, -0.02), z_planes=(1574.5, 1579.5, 1590.5, 1595.5), coverage=1.042, extra_id=1),
        Ring(r_centre=990.0, n_phi=48, phi0=0.0, hx_inner=64.6, hx_outer=70.0, hy=78.0, stereo=(0.02, -0.02), z_planes=(1604.5, 1609.5, 1620.5, 1625.5), coverage=1.039, extra_id=2),
    )),
    EndcapLayer(30, 6, 'LongStrip', z=1900.0, rmin=742.0, rmax=1068.0, sensor_z=(1874.5, 1925.5), sensor_thickness=0.25, x0=0.0278, envelope=(720.0, 1095.0, 100.0), n_surfaces=192, resolution=(0.072, None), measurement_dim=1, rings=(
        Ring(r_centre=820.0, n_phi=48, phi0=0.0, hx_inner=53.2, hx_outer=58.6, hy=78.0, stereo=(0.02, -0.02), z_planes=(1874.5, 1879.5, 1890.5, 1895.5), coverage=1.042, extra_id=1),
        Ring(r_centre=990.0, n_phi=48, phi0=0.0, hx_inner=64.6, hx_outer=70.0, hy=78.0, stereo=(0.02, -0.02), z_planes=(1904.5, 1909.5, 1920.5, 1925.5), coverage=1.039, extra_id=2),
    )),
    EndcapLayer(30, 8, 'LongStrip', z=2250.0, rmin=742.0, rmax=1068.0, sensor_z=(2224.5, 2275.5), sensor_thickness=0.25, x0=0.0278, envelope=(720.0, 1095.0, 100.0), n_surfaces=192, resolution=(0.072, None), measurement_dim=1, rings=(
        Ring(r_centre=820.0, n_phi=48, phi0=0.0, hx_inner=53.2, hx_outer=58.6, hy=78.0, stereo=(0.02, -0.02), z_planes=(2224.5, 2229.5, 2240.5, 2245.5), coverage=1.042, extra_id=1),
        Ring(r_centre=990.0, n_phi=48, phi0=0.0, hx_inner=64.6, hx_outer=70.0, hy=78.0, stereo=(0.02, -0.02), z_planes=(2254.5, 2259.5, 2270.5, 2275.5), coverage=1.039, extra_id=2),
    )),
    EndcapLayer(30, 10, 'LongStrip', z=2600.0, rmin=742.0, rmax=1068.0, sensor_z=(2574.5, 2625.5), sensor_thickness=0.25, x0=0.0278, envelope=(720.0, 1095.0, 100.0), n_surfaces=192, resolution=(0.072, None), measurement_dim=1, rings=(
        Ring(r_centre=820.0, n_phi=48, phi0=0.0, hx_inner=53.2, hx_outer=58.6, hy=78.0, stereo=(0.02, -0.02), z_planes=(2574.5, 2579.5, 2590.5, 2595.5), coverage=1.042, extra_id=1),
        Ring(r_centre=990.0, n_phi=48, phi0=0.0, hx_inner=64.6, hx_outer=70.0, hy=78.0, stereo=(0.02, -0.02), z_planes=(2604.5, 2609.5, 2620.5, 2625.5), coverage=1.039, extra_id=2),
    )),
    EndcapLayer(30, 12, 'LongStrip', z=3000.0, rmin=742.0, rmax=1068.0, sensor_z=(2974.5, 3025.5), sensor_thickness=0.25, x0=0.0278, envelope=(720.0, 1095.0, 100.0), n_surfaces=192, resolution=(0.072, None), measurement_dim=1, rings=(
        Ring(r_centre=820.0, n_phi=48, phi0=0.0, hx_inner=53.2, hx_outer=58.6, hy=78.0, stereo=(0.02, -0.02), z_planes=(2974.5, 2979.5, 2990.5, 2995.5), coverage=1.042, extra_id=1),
        Ring(r_centre=990.0, n_phi=48, phi0=0.0, hx_inner=64.6, hx_outer=70.0, hy=78.0, stereo=(0.02, -0.02), z_planes=(3004.5, 3009.5, 3020.5, 3025.5), coverage=1.039, extra_id=2),
    )),
)

LAYERS = tuple(
    sorted(BARRELS + ENDCAPS, key=lambda l_: (l_.volume_id, l_.layer_id))
)

BEAM_PIPE = PassiveCylinder("BeamPipe", 24.0, 4000.0, 0.8, 0.00227, BERYLLIUM)
#: pixel support tube (between the pixels and the short strips)
PST = PassiveCylinder("PST", 203.0, 2000.0, 2.0, 0.00712, CARBON_FIBER)
PIXEL_ENDPLATES = (
    PassiveDisc("PixelEndplateN", 16, 2, -1950.0, 40.0, 189.0, 10.0, 0.0356, CARBON_FIBER),
    PassiveDisc("PixelEndplateP", 18, 16, 1950.0, 40.0, 189.0, 10.0, 0.0356, CARBON_FIBER),
)

#: x/X0 at eta = 0 of the ODD (Geant4 material recording, |eta| < 0.067)
MATERIAL_REFERENCE_ETA0 = {
    "beampipe": 0.0023,
    "pixel": 0.0488,  # r 25-200 mm
    "short_strip": 0.0751,  # r 202-720 mm, PST included
    "long_strip": 0.0599,  # r 720-1140 mm
}


def layers(volume_id=None, kind=None):
    """Sensitive layers, optionally of one volume and/or kind ('barrel', 'endcap')."""
    return tuple(
        l_ for l_ in LAYERS
        if (volume_id is None or l_.volume_id == volume_id) and (kind is None or l_.kind == kind)
    )


def layer(volume_id: int, layer_id: int):
    for l_ in LAYERS:
        if l_.volume_id == volume_id and l_.layer_id == layer_id:
            return l_
    raise KeyError(f"no sensitive ODD layer (volume {volume_id}, layer {layer_id})")


def subdetector_of(volume_id: int) -> str:
    for name, vols in VOLUMES.items():
        if volume_id in vols:
            return name
    raise KeyError(f"volume {volume_id} is not an ODD tracker volume")


def n_surfaces(volume_id=None) -> int:
    return sum(l_.n_surfaces for l_ in layers(volume_id))
