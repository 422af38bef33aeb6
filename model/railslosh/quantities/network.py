"""Registry of the network's per-run output quantities: one value per run for the whole
network (every track of a study, both rails), with unit and meaning (docs/network.md).

Every track of a study runs the same design rows, so run i is the same train on every line
and a sum over the network's tracks is the damage of that train's passage over all of them.
The per-track quantities are :mod:`railslosh.quantities.outputs`'s; these are computed from
them by :func:`railslosh.study.analysis.network.network_runs` and stored in
``network/runs.nc``.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class NetworkSpec:
    name: str
    units: str
    long_name: str
    #: gets sensitivity indices (network/indices.nc) when it varies over the runs
    analysed: bool = True
    #: a damage measure: NaN in a run whose damage is withheld on some track (lift-off)
    damage: bool = True


NETWORK_OUTPUTS: dict[str, NetworkSpec] = {}


def register(spec: NetworkSpec) -> NetworkSpec:
    NETWORK_OUTPUTS[spec.name] = spec
    return spec


def attrs_of(name: str) -> dict:
    spec = NETWORK_OUTPUTS[name]
    return {"units": spec.units, "long_name": spec.long_name}


def analysed_names() -> list[str]:
    return [s.name for s in NETWORK_OUTPUTS.values() if s.analysed]


_N = NetworkSpec
for _spec in (
    _N(
        "network_damage_index",
        "1",
        "damage of one train passage over the whole network (sum over tracks and rails of "
        "damage_total) over the damage of the static wheel load on the same rail length",
    ),
    _N(
        "network_damage_total",
        "N^n",
        "damage of one train passage over the whole network: sum over tracks and rails of "
        "damage_total",
        analysed=False,  # its logarithm is mostly n ln F: the exponent's units (docs/field.md)
    ),
    _N(
        "network_peak_relative_damage",
        "1",
        "largest segment damage over the static segment damage anywhere on the network "
        "(every track, both rails)",
    ),
    _N(
        "network_km_above_threshold",
        "km",
        "track length whose segment damage exceeds field.threshold times the static segment "
        "damage on either rail, summed over the network's tracks",
    ),
    _N(
        "network_sloshing_effect_frozen",
        "percent",
        "change of the network's damage (sum over tracks and rails) by sloshing against the "
        "same load frozen",
    ),
    _N(
        "network_sloshing_effect_damped",
        "percent",
        "change of the network's damage (sum over tracks and rails) by sloshing against a "
        "heavily damped liquid",
    ),
    _N(
        "network_unsafe",
        "1",
        "1 where the wheel unloading exceeds the unloading limit on some track and rail of the "
        "network, else 0",
        damage=False,
    ),
    _N(
        "network_lift_off",
        "1",
        "1 where the wheels lift off on some track and rail of the network, else 0",
        damage=False,
    ),
):
    register(_spec)
