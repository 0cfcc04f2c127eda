"""The detectors the seeder knows, each in its own package; importing this one
registers their profiles by name with the engine (``HoughConfig(detector="odd")``).

A new detector is a new package here with its profile, and one line below."""

from __future__ import annotations

from acts_hough.detectors.generic import GENERIC
from acts_hough.detectors.odd.profile import ODD
from acts_hough.hough.layers import get_profile, register_profile

for _profile in (ODD, GENERIC):
    register_profile(_profile)

__all__ = ["GENERIC", "ODD", "get_profile"]
