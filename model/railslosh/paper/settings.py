"""The fixed scenarios of the paper reproduction and its resolution.

Deterministic scenarios (no sampling): Table 1 values at fill level 0.5 on the bundled
``paper-path`` track; speeds 30, 50, 70 km/h plus a sweep every ``speed_step_kmh``
from 20 to 80 km/h; liquid damping light 1000, medium 3000, heavy 5000 N m s/rad (the
paper's Table 1 prints "1000, 5000 and 3000 (light, medium and heavy)"; read as
monotone); power laws 3 and 4; the sloshing cargo against both reference cargoes
(``damped``: the paper's non-sloshing cargo with the same static properties, and
``frozen``: liquid locked to the tank); layout ``paper`` (one contact point carries the
side force), 10 m segments, right rail.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

FILL_LEVEL = 0.5
SPEEDS_KMH = (30.0, 50.0, 70.0)
DAMPINGS = {"light": 1000.0, "medium": 3000.0, "heavy": 5000.0}  # N m s/rad
LAWS = (3, 4)
REFERENCES = ("damped", "frozen")  # damped first: the reading that matches the paper's text
SWEEP_KMH = (20.0, 80.0)
SEGMENT_LENGTH = 10.0  # m
RAIL = "right"  # the paper's wheel forces are those of the right side
INITIAL_SLOSH_RATE = 0.1  # rad/s, Figure 3
#: the paper's assumption: the design cant acts only as the in-plane gravity -g u / e, its
#: roll of the track plane is left out, and the irregular track's cross-level rolls the
#: plane by psi'' = v^2 c'' / e (the formulation of the reproduction's numbers).  The library
#: default is True (docs/model.md, "The cant rolls the car").  The paper's track has no cant,
#: so on it this setting changes only the irregular-track section's formulation.
CANT_ROLL = False

#: the paper's stated numbers (section 4 and the abstract)
PAPER = {
    "roll_over_slosh": 0.1,
    "peak_increment_low": 5.0,
    "peak_increment_high": 20.0,
    "effect70_n3_light": 1.75,
    "effect70_n3_heavy": 0.72,
    "effect70_n4_light": 3.55,
    "effect70_n4_heavy": 1.9,
    "halving": 0.5,
    "speed_exponent": 2.0,
    "ratio70_n4": 34.0,
    "ratio70_n3": 14.0,
    "hot_spot_percent": 34.0,
}

#: the measures of damage_batch kept in each scenario grid
GRID_VARIABLES = (
    "sloshing_effect_damped",
    "sloshing_effect_frozen",
    "peak_increment_damped",
    "peak_increment_frozen",
    "hot_spot_ratio",
    "hot_spot_station",
    "damage_total",
    "damage_index",
    "peak_force",
    "min_force",
)


@dataclass(frozen=True)
class Settings:
    """Resolution of the reproduction; ``coarse`` is the test-suite setting."""

    speed_step_kmh: float = 5.0
    damping_step: float = 500.0  # N m s/rad, Figure 7's damping grid
    free_duration: float = 1000.0  # s, Figure 3
    free_dt: float = 0.02  # s, uniform step after free_switch
    free_switch: float = 1.0  # s, end of the log-spaced part of the time grid
    free_log_points: int = 400
    fill_points: int = 37  # fill levels of the modal-vs-paper frequency panel
    coarse: bool = False

    @classmethod
    def make(cls, speed_step_kmh: float = 5.0, coarse: bool = False) -> Settings:
        step = float(speed_step_kmh)
        if not (math.isfinite(step) and step > 0):
            raise ValueError(f"speed_step_kmh must be positive, got {speed_step_kmh!r}")
        if not coarse:
            return cls(speed_step_kmh=step)
        return cls(
            speed_step_kmh=max(step, 10.0),
            damping_step=2000.0,
            free_duration=100.0,
            free_dt=0.05,
            free_log_points=120,
            fill_points=10,
            coarse=True,
        )

    def sweep_speeds(self) -> np.ndarray:
        lo, hi = SWEEP_KMH
        count = int(math.floor((hi - lo) / self.speed_step_kmh + 1e-9)) + 1
        sweep = lo + self.speed_step_kmh * np.arange(count)
        return np.unique(np.round(np.concatenate([sweep, SPEEDS_KMH]), 9))

    def damping_grid(self) -> np.ndarray:
        lo, hi = DAMPINGS["light"], DAMPINGS["heavy"]
        count = int(math.floor((hi - lo) / self.damping_step + 1e-9)) + 1
        grid = lo + self.damping_step * np.arange(count)
        return np.unique(np.concatenate([grid, list(DAMPINGS.values())]))


def scenario_params(**extra) -> dict:
    """Table 1 values (the defaults) at the paper's fill level, plus ``extra``."""
    return {"fill_level": FILL_LEVEL, **extra}
