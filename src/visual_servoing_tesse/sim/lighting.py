"""Lighting of the simulated RGB camera: the sun, the sky, exposure and white balance, by seed.

A :class:`Lighting` is everything about one scene's light that the RGB renderer needs.
Irradiances are relative (1.0 = a sunny noon ground, about), colours are display values
0-255 before exposure. ``Lighting.from_seed(seed)`` picks it:

* seeds 0-5 are named presets (``PRESETS``) so tests and evaluations can choose a look:
  ``BRIGHT_SEEDS`` = (0, 5) ("noon", "glare"), ``DARK_SEEDS`` = (3, 4) ("evening", "dusk");
  1 "morning" and 2 "overcast" lie between;
* any other seed draws the sun (azimuth, elevation, strength), the ambient light, the
  exposure and the white balance from ``np.random.default_rng(seed)`` within ``RANDOM_RANGES``;
  ``Lighting.kind`` says whether the result counts as "bright", "dark" or "medium".
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Dict, Tuple

import numpy as np

#: [-] scene brightness (``Lighting.brightness``) at or above which a lighting is "bright"
BRIGHT_AT = 0.95
#: [-] ... and at or below which it is "dark"
DARK_AT = 0.55
#: [rad] the sun never goes lower than this (the cone's shadow stays a few metres long)
MIN_SUN_ELEVATION = math.radians(4.0)

RGB = Tuple[float, float, float]


@dataclass(frozen=True)
class Lighting:
    """One scene's light (frozen: safe to share). Angles in radians, world frame."""
    name: str
    sun_azimuth: float          # [rad] direction toward the sun, CCW from world +x
    sun_elevation: float        # [rad] above the horizon
    sun: float                  # [-] direct irradiance on a surface facing the sun
    ambient: float              # [-] sky (diffuse) irradiance on a horizontal surface
    exposure: float             # [-] camera gain applied to everything
    white_balance: RGB          # [-] per-channel gains (r, g, b), green = 1
    sky_zenith: RGB             # [0-255] sky colour straight up
    sky_horizon: RGB            # [0-255] sky colour at the horizon
    noise_sigma: float          # [DN] sensor read noise, standard deviation at noise scale 1

    def __post_init__(self):
        if not (MIN_SUN_ELEVATION <= self.sun_elevation <= math.pi / 2):
            raise ValueError(f"sun elevation {self.sun_elevation} rad out of "
                             f"[{MIN_SUN_ELEVATION:.3f}, pi/2]")
        if min(self.sun, self.ambient, self.exposure, self.noise_sigma) < 0:
            raise ValueError("sun, ambient, exposure and noise_sigma must be >= 0")

    @property
    def sun_direction(self) -> np.ndarray:
        """(3,) unit vector toward the sun in the world frame (z up)."""
        ce = math.cos(self.sun_elevation)
        return np.array([ce * math.cos(self.sun_azimuth), ce * math.sin(self.sun_azimuth),
                         math.sin(self.sun_elevation)])

    @property
    def ground_irradiance(self) -> float:
        """[-] on the flat ground in the sun (ambient + direct)."""
        return self.ambient + self.sun * math.sin(self.sun_elevation)

    @property
    def brightness(self) -> float:
        """[-] exposure times the sunlit ground's irradiance: how bright the road looks."""
        return self.exposure * self.ground_irradiance

    @property
    def kind(self) -> str:
        """"bright", "dark" or "medium" (by ``brightness``; see BRIGHT_AT, DARK_AT)."""
        b = self.brightness
        return "bright" if b >= BRIGHT_AT else "dark" if b <= DARK_AT else "medium"

    @classmethod
    def from_seed(cls, seed: int) -> Lighting:
        """The preset ``seed`` (0-5) or a random lighting drawn from ``seed``."""
        seed = int(seed)
        if seed < 0:
            raise ValueError(f"lighting seed must be >= 0, got {seed}")
        if seed in PRESETS:
            return PRESETS[seed]
        rng = np.random.default_rng([0x11647, seed])
        r = RANDOM_RANGES
        elevation = rng.uniform(*r["sun_elevation"])
        sun = rng.uniform(*r["sun"])
        wb = rng.uniform(*r["white_balance"], size=2)
        # Low sun: warmer light and a redder horizon; a weak sun: a greyer sky.
        warm = 1.0 - min(1.0, elevation / WARM_BELOW)
        clear = min(1.0, sun / CLEAR_SUN)
        zenith = _mix(GREY_ZENITH, BLUE_ZENITH, clear)
        horizon = _mix(_mix(GREY_HORIZON, BLUE_HORIZON, clear), RED_HORIZON, warm * clear)
        return cls(name=f"random-{seed}", sun_azimuth=rng.uniform(-math.pi, math.pi),
                   sun_elevation=elevation, sun=sun, ambient=rng.uniform(*r["ambient"]),
                   exposure=rng.uniform(*r["exposure"]),
                   white_balance=(float(wb[0]) * (1 + WARM_TINT * warm), 1.0,
                                  float(wb[1]) * (1 - WARM_TINT * warm)),
                   sky_zenith=zenith, sky_horizon=horizon,
                   noise_sigma=rng.uniform(*r["noise_sigma"]))

    def with_(self, **changes) -> Lighting:
        """A copy with some fields changed (tests, experiments)."""
        return replace(self, **changes)


def _mix(a: RGB, b: RGB, t: float) -> RGB:
    return tuple(float(x + (y - x) * t) for x, y in zip(a, b))


# Random lightings' sky colours [0-255] and how the sun's height and strength pick them.
WARM_BELOW = math.radians(35.0)    # [rad] a sun below this warms the light and the horizon
CLEAR_SUN = 0.6                    # [-] a sun this strong (or more) has a clear blue sky
WARM_TINT = 0.08                   # [-] red gain up, blue down, with the sun on the horizon
GREY_ZENITH, BLUE_ZENITH = (150.0, 155.0, 165.0), (70.0, 125.0, 205.0)
GREY_HORIZON, BLUE_HORIZON = (200.0, 205.0, 212.0), (190.0, 210.0, 235.0)
RED_HORIZON = (235.0, 170.0, 120.0)

#: Ranges of the random lightings (seeds >= len(PRESETS)), each (low, high).
RANDOM_RANGES: Dict[str, Tuple[float, float]] = {
    "sun_elevation": (math.radians(6.0), math.radians(70.0)),   # [rad]
    "sun": (0.1, 0.85),                                          # [-]
    "ambient": (0.3, 0.6),                                       # [-]
    "exposure": (0.7, 1.35),                                     # [-]
    "white_balance": (0.9, 1.1),                                 # [-] red and blue gains
    "noise_sigma": (1.5, 4.0),                                   # [DN]
}

#: The named lightings, by seed.
PRESETS: Dict[int, Lighting] = {
    0: Lighting("noon", math.radians(150.0), math.radians(60.0), 0.70, 0.42, 1.00,
                (1.0, 1.0, 1.0), (70.0, 125.0, 210.0), (190.0, 212.0, 238.0), 2.0),
    1: Lighting("morning", math.radians(-60.0), math.radians(22.0), 0.75, 0.40, 0.95,
                (1.06, 1.0, 0.92), (85.0, 130.0, 200.0), (225.0, 200.0, 170.0), 2.0),
    2: Lighting("overcast", math.radians(40.0), math.radians(45.0), 0.12, 0.78, 0.92,
                (0.96, 1.0, 1.04), (150.0, 155.0, 165.0), (205.0, 208.0, 214.0), 2.5),
    3: Lighting("evening", math.radians(100.0), math.radians(10.0), 0.80, 0.22, 1.15,
                (1.12, 1.0, 0.85), (70.0, 90.0, 150.0), (240.0, 165.0, 110.0), 3.0),
    4: Lighting("dusk", math.radians(-120.0), math.radians(5.0), 0.25, 0.30, 1.10,
                (1.05, 1.0, 0.95), (45.0, 55.0, 95.0), (190.0, 130.0, 110.0), 4.0),
    5: Lighting("glare", math.radians(10.0), math.radians(35.0), 0.85, 0.50, 1.15,
                (1.0, 1.0, 1.02), (95.0, 150.0, 225.0), (215.0, 225.0, 240.0), 1.5),
}

BRIGHT_SEEDS = tuple(s for s, lt in PRESETS.items() if lt.kind == "bright")
DARK_SEEDS = tuple(s for s, lt in PRESETS.items() if lt.kind == "dark")
