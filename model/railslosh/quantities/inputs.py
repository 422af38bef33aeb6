"""Registry of the quantities a run takes: vehicle parameters and run quantities.

``PARAMETERS`` are the vehicle parameters (the paper's Table 1; SI units), ``RUN_QUANTITIES``
the per-run quantities that are not vehicle properties (``speed_kmh`` in km/h at this
user-facing edge, ``damage_exponent``, the speed profile's ``speed_factor``,
``max_speed_kmh``, ``acceleration`` and ``braking``).  ``INPUTS`` is both: everything a
study can sample or fix.  Each entry has its unit, its allowed range and its default, once.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from railslosh.errors import ParameterError


@dataclass(frozen=True)
class ParameterSpec:
    name: str
    default: float
    unit: str
    long_name: str
    symbol: str
    low: float  # allowed range; see ``low_open``/``high_open``
    high: float
    low_open: bool = False
    high_open: bool = False

    def allowed(self) -> str:
        lo = "(" if self.low_open else "["
        hi = ")" if self.high_open else "]"
        hi_v = "inf" if math.isinf(self.high) else f"{self.high:g}"
        return f"{lo}{self.low:g}, {hi_v}{hi}" + (f" {self.unit}" if self.unit != "1" else "")

    def out_of_range(self, value) -> np.ndarray:
        """Boolean array: True where a value is not finite or outside the allowed range."""
        v = np.asarray(value, dtype=float)
        bad = ~np.isfinite(v)
        bad |= (v <= self.low) if self.low_open else (v < self.low)
        bad |= (v >= self.high) if self.high_open else (v > self.high)
        return bad

    def check(self, value) -> None:
        v = np.asarray(value, dtype=float)
        bad = self.out_of_range(v)
        if np.any(bad):
            first = v.ravel()[np.flatnonzero(bad.ravel())[0]]
            where = "" if v.ndim == 0 else f" (run {int(np.flatnonzero(bad.ravel())[0])})"
            what = "is outside the allowed range" if math.isfinite(first) else "must be finite, in"
            raise ParameterError(
                f"parameter '{self.name}' = {first:g}{where} {what} {self.allowed()}"
            )


_INF = math.inf
_S = ParameterSpec
#: highest running speed (km/h) a run may have
MAX_SPEED_KMH = 400.0
PARAMETERS: dict[str, ParameterSpec] = {
    p.name: p
    for p in [
        _S(
            "contact_arm",
            1.49,
            "m",
            "lateral distance between left and right wheel-rail contact points",
            "b",
            0.0,
            _INF,
            low_open=True,
        ),
        _S(
            "track_gauge",
            1.43,
            "m",
            "track gauge (informational; the moment arm is contact_arm)",
            "SG",
            0.0,
            _INF,
            low_open=True,
        ),
        _S(
            "roll_arm",
            0.7,
            "m",
            "roll centre to centre of gravity of the sprung body",
            "L_OC = r_c",
            0.0,
            _INF,
        ),
        _S(
            "tank_centre_height",
            2.52,
            "m",
            "roll centre to tank axis",
            "L_OA",
            0.0,
            _INF,
            low_open=True,
        ),
        _S("roll_centre_height", 0.23, "m", "rail plane to roll centre", "c", 0.0, _INF),
        _S(
            "spring_stiffness",
            5.0e6,
            "N/m",
            "stiffness of one suspension spring (4 springs)",
            "k_s",
            0.0,
            _INF,
        ),
        _S(
            "spring_damping",
            1.2e4,
            "N s/m",
            "damping of one suspension damper (4 dampers)",
            "c_s",
            0.0,
            _INF,
        ),
        _S(
            "spring_track",
            2.0,
            "m",
            "lateral spacing of the suspension springs",
            "SW",
            0.0,
            _INF,
            low_open=True,
        ),
        _S(
            "sprung_mass",
            8000.0,
            "kg",
            "mass of bogie, chassis and tank",
            "m_B",
            0.0,
            _INF,
            low_open=True,
        ),
        _S(
            "roll_inertia",
            5000.0,
            "kg m2",
            "roll moment of inertia of the sprung body about the roll centre",
            "I_p",
            0.0,
            _INF,
            low_open=True,
        ),
        _S("tank_radius", 1.54, "m", "inner radius of the tank", "r", 0.0, _INF, low_open=True),
        _S(
            "tank_capacity",
            113.55,
            "m3",
            "tank volume (30 000 US gal)",
            "V",
            0.0,
            _INF,
            low_open=True,
        ),
        _S(
            "liquid_density",
            780.0,
            "kg/m3",
            "density of the liquid cargo (gasoline)",
            "rho",
            0.0,
            _INF,
            low_open=True,
        ),
        _S(
            "fill_level",
            0.5,
            "1",
            "liquid volume over tank volume",
            "f",
            0.0,
            1.0,
            low_open=True,
            high_open=True,
        ),
        _S(
            "liquid_damping",
            3000.0,
            "N m s/rad",
            "rotational damping of the liquid relative to the tank wall",
            "C",
            0.0,
            _INF,
        ),
        _S(
            "damped_liquid_damping",
            2.0e5,
            "N m s/rad",
            "liquid damping of the 'damped' (non-sloshing) reference cargo",
            "C_ref",
            0.0,
            _INF,
        ),
        # a property of the run's track rather than of the car; a gain of the irregularity
        # channel (railslosh.excitation.irregular), so it is resolved with the car's parameters
        _S(
            "irregularity_scale",
            1.0,
            "1",
            "factor on the amplitude of the track irregularities (1: the spectrum's)",
            "s_irr",
            0.0,
            10.0,
        ),
    ]
}

RUN_QUANTITIES: dict[str, ParameterSpec] = {
    p.name: p
    for p in [
        # up to 400 km/h: above any freight or tank-car service speed
        _S("speed_kmh", 50.0, "km/h", "running speed", "v", 0.0, MAX_SPEED_KMH, low_open=True),
        _S("damage_exponent", 4.0, "1", "exponent n of the power law", "n", 1.0, 10.0),
        # the speed profile of a track with speed limits (railslosh.track.speed,
        # docs/speed.md: the defaults and their sources)
        _S(
            "speed_factor",
            1.0,
            "1",
            "running speed as a fraction of the line's speed limit",
            "f_v",
            0.0,
            1.5,
            low_open=True,
        ),
        # UIC wagon speed regimes: "S" 100 km/h loaded (most EU tank wagons), "SS" 120 km/h
        _S(
            "max_speed_kmh",
            100.0,
            "km/h",
            "the train's maximum speed",
            "v_max",
            0.0,
            MAX_SPEED_KMH,
            low_open=True,
        ),
        _S(
            "acceleration",
            0.15,
            "m/s2",
            "traction acceleration of the train (constant: v^2 linear in s)",
            "a",
            0.0,
            2.0,
            low_open=True,
        ),
        _S(
            "braking",
            0.35,
            "m/s2",
            "service braking deceleration of the train (constant)",
            "b",
            0.0,
            3.0,
            low_open=True,
        ),
        # model-form uncertainty: a categorical factor as a uniform variable (docs/workflow.md)
        _S(
            "sloshing_model_factor",
            0.0,
            "1",
            "choice of liquid model as a study factor: [0, 0.5) the paper's pendulum, "
            "[0.5, 1] the modal pendulum of linear sloshing theory",
            "M",
            0.0,
            1.0,
        ),
    ]
}

#: run quantities of a study with track irregularities (its `irregularity` section): the track
#: class as a factor (FRA classes are whole numbers: a run takes the nearest one) and the
#: realisation, drawn from a pool (the factor's [0, 1] split into `pool` equal bins)
IRREGULARITY_FACTORS = {
    "irregularity_class": _S(
        "irregularity_class",
        4.0,
        "1",
        "FRA track class of the run's irregularities (nearest whole class)",
        "k",
        1.0,
        6.0,
    ),
    "irregularity_seed": _S(
        "irregularity_seed",
        0.0,
        "1",
        "realisation of the run's irregularities: [0, 1] into the pool's equal bins",
        "r",
        0.0,
        1.0,
    ),
}
RUN_QUANTITIES.update(IRREGULARITY_FACTORS)

#: the categorical factors: name -> (choices, the model key they set)
CATEGORICAL = {"sloshing_model_factor": (("paper", "modal"), "sloshing_model")}


def category(name: str, value):
    """The choice a categorical factor's value in [0, 1] stands for (equal-width bins)."""
    choices, _ = CATEGORICAL[name]
    i = np.minimum((np.asarray(value, dtype=float) * len(choices)).astype(int), len(choices) - 1)
    return np.asarray(choices)[i]


#: everything a study can sample or fix
INPUTS: dict[str, ParameterSpec] = {**PARAMETERS, **RUN_QUANTITIES}


def spec(name: str) -> ParameterSpec:
    """The registry entry of ``name``; ParameterError naming the allowed names otherwise."""
    try:
        return INPUTS[name]
    except KeyError:
        raise ParameterError(
            f"unknown parameter '{name}'; known parameters: {', '.join(INPUTS)}"
        ) from None


def defaults() -> dict[str, float]:
    """Table 1 values (and the project's defaults for the rest) of the vehicle parameters."""
    return {name: s.default for name, s in PARAMETERS.items()}
