"""Human labels of the figures: names and units from the quantity registries
(:mod:`railslosh.quantities.inputs`, :mod:`railslosh.quantities.outputs`), never code names.

A label is a short name, the rail where it has one, and the registry's unit in brackets:
``"ln(max/min segment damage), right rail [-]"``, ``"speed v [km/h]"``.  The short names
below shorten the registry's long names for an axis; a quantity without one gets its
registry long name (up to the first ``":"`` or ``" ("``), with any code name in it replaced.
"""

from __future__ import annotations

import re

from railslosh.quantities import inputs as input_registry
from railslosh.quantities import outputs as output_registry

#: registry units as an axis shows them
UNITS = {
    "1": "-",
    "percent": "%",
    "m s-2": "m/s²",
    "kg m2": "kg m²",
    "m3": "m³",
    "kg/m3": "kg/m³",
    "m/s2": "m/s²",
}

#: short names of inputs (for an axis or a legend); the others use the registry's long name
INPUT_NAMES = {
    "contact_arm": "contact arm",
    "track_gauge": "track gauge",
    "roll_arm": "roll arm",
    "tank_centre_height": "tank centre height",
    "roll_centre_height": "roll centre height",
    "spring_track": "spring track",
    "tank_capacity": "tank volume",
    "fill_level": "fill level",
    "liquid_damping": "liquid damping",
    "damped_liquid_damping": "damping of the damped reference",
    "spring_stiffness": "spring stiffness",
    "spring_damping": "spring damping",
    "speed_kmh": "speed",
    "speed_factor": "speed factor (of the limit)",
    "max_speed_kmh": "train's maximum speed",
    "acceleration": "acceleration",
    "braking": "braking deceleration",
    "damage_exponent": "damage exponent",
    "sloshing_model_factor": "liquid model (< 0.5 paper, ≥ 0.5 modal)",
    "irregularity_scale": "irregularity amplitude",
    "irregularity_seed": "irregularity realisation",
    "irregularity_class": "FRA track class",
    "sprung_mass": "sprung mass",
    "roll_inertia": "roll inertia",
    "tank_radius": "tank radius",
    "liquid_density": "liquid density",
}

#: short names of outputs; ``{reference}`` is the reference cargo of a comparison
OUTPUT_NAMES = {
    "damage_profile": "segment damage",
    "hot_spot_ratio": "max/min segment damage",
    "hot_spot_ratio_p99_p50": "99th/50th percentile of segment damage",
    "hot_spot_station": "station of the most damaged segment",
    "damage_total": "total rail damage",
    "damage_index": "total damage / static",
    "peak_force": "peak wheel force",
    "min_force": "minimum wheel force",
    "unloading_ratio": "wheel unloading dQ/Q0",
    "unloading_station": "station of the largest unloading",
    "lift_off": "wheel lift-off (1: yes)",
    "unsafe": "unloading above the limit (1: yes)",
    "overturning_acceleration": "overturning acceleration",
    "sloshing_effect": "extra total damage of the sloshing over the {reference} cargo",
    "peak_increment": "extra peak force of the sloshing over the {reference} cargo",
}

_CODE = re.compile(r"\b[a-z][a-z0-9]*(?:_[a-z0-9]+)+\b")


def unit_text(unit: str) -> str:
    return UNITS.get(str(unit), str(unit))


def symbol_text(symbol: str) -> str:
    """A registry symbol as matplotlib mathtext: ``"k_s"`` -> ``"$k_{s}$"``."""
    greek = {"rho": r"\rho"}
    base, _, sub = str(symbol).partition("_")
    base = greek.get(base, base)
    return f"${base}_{{{sub}}}$" if sub else f"${base}$"


def _plain(text: str) -> str:
    """``text`` with every code name (a_b) replaced by its short name or by words."""

    def repl(m):
        name = m.group(0)
        return INPUT_NAMES.get(name) or OUTPUT_NAMES.get(name) or name.replace("_", " ")

    return _CODE.sub(repl, text)


def _short_long_name(long_name: str) -> str:
    head = re.split(r": | \(", long_name, maxsplit=1)[0]
    return _plain(head)


def parameter_name(name: str) -> str:
    """The short name of an input (no unit): ``"fill level"``."""
    name = str(name)
    if name in INPUT_NAMES:
        return INPUT_NAMES[name]
    try:
        return _short_long_name(input_registry.spec(name).long_name)
    except Exception:  # not in the registry (a study-defined factor): its name in words
        return name.replace("_", " ")


def parameter_label(name: str) -> str:
    """The axis label of an input: short name, symbol and unit, ``"speed v [km/h]"``."""
    name = str(name)
    try:
        s = input_registry.spec(name)
    except Exception:
        return f"{parameter_name(name)} [?]"
    symbol = f" {symbol_text(s.symbol)}" if s.symbol and "=" not in s.symbol else ""
    return f"{parameter_name(name)}{symbol} [{unit_text(s.unit)}]"


def split_output(name: str) -> tuple[str, str | None, str]:
    """A study output's stored name -> (quantity, rail or None, transform):
    ``"log_hot_spot_ratio_right"`` -> ``("hot_spot_ratio", "right", "log")``."""
    name = str(name)
    transform = "none"
    if name.startswith("log_"):
        transform, name = "log", name[4:]
    rail = None
    for r in output_registry.RAILS:
        if name.endswith(f"_{r}"):
            rail, name = r, name[: -len(r) - 1]
            break
    return name, rail, transform


def quantity_name(quantity: str) -> tuple[str, str]:
    """(short name, unit) of an output quantity of the registry (comparisons included)."""
    quantity = str(quantity)
    try:
        spec = output_registry.spec_of(quantity)
    except KeyError:
        return quantity.replace("_", " "), "?"
    ref = quantity.removeprefix(f"{spec.name}_") if spec.kind == "comparison" else ""
    if spec.name in OUTPUT_NAMES:
        text = OUTPUT_NAMES[spec.name].format(reference=ref)
    else:
        text = _short_long_name(output_registry.attrs_of(quantity)["long_name"])
    return text, unit_text(spec.units)


def output_label(name_or_spec, *, unit: bool = True) -> str:
    """The label of a study output: a stored name (``"log_hot_spot_ratio_right"``) or an
    ``outputs:`` entry (``{quantity, rail, transform}``)."""
    if isinstance(name_or_spec, dict):
        q = name_or_spec["quantity"]
        rail = name_or_spec.get("rail", "right")
        tr = name_or_spec.get("transform", "none")
    else:
        q, rail, tr = split_output(name_or_spec)
    text, u = quantity_name(q)
    if tr == "log":
        text = f"ln({text})" if u == "-" else f"ln({text} / {u})"
        u = "-"
    if rail:
        text += f", {rail} rail"
    return f"{text} [{u}]" if unit else text
