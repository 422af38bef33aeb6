"""Checks of a study configuration's values that hold for every key (part of
:func:`railslosh.study.config.validate_study`; imports nothing heavy): every number is
finite, the output folders are named, and the model keys fit the study's analyses.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping


def key_path(parts) -> str:
    """``model.lead_in``, ``tracks[0].irregularity.band[1]``: a key's place in a config."""
    out = ""
    for p in parts:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else str(p))
    return out


def check_finite(node, fail: Callable[[str], None], parts=()) -> None:
    """Every number of the configuration is finite: NaN and inf (YAML's ``.nan``, ``.inf``,
    ``--config key=nan``) are refused wherever they appear, naming the key."""
    if isinstance(node, Mapping):
        for key, value in node.items():
            check_finite(value, fail, (*parts, key))
    elif isinstance(node, list | tuple):
        for i, value in enumerate(node):
            check_finite(value, fail, (*parts, i))
    elif isinstance(node, float) and not math.isfinite(node):
        where = key_path(parts) or "the configuration"
        fail(f"{where}: must be a finite number, got {node!r} (NaN and inf are not values)")


def check_folders(cfg: Mapping, fail: Callable[[str], None]) -> None:
    for key in ("results_dir", "reports_dir"):
        if not str(cfg[key]).strip():
            fail(
                f"{key}: empty; give a folder, relative to the working directory "
                f"(default: {key.split('_')[0]})"
            )


def check_model(cfg: Mapping, fail: Callable[[str], None]) -> None:
    if not cfg["model"]["store_profiles"]:
        fail(
            "model.store_profiles: false leaves the study's analysis along the rail (field.nc, "
            "the maps, segments.geojson; docs/field.md) without the damage profiles it maps; "
            "remove the key (true is the only value a study can run with)"
        )
    channels = cfg["model"].get("channels") or []
    if channels:  # the registry imports numpy: read only when the key is used
        from railslosh.excitation import CHANNELS

        for i, name in enumerate(channels):
            if name not in CHANNELS:
                fail(
                    f"model.channels[{i}]: '{name}' is not an excitation channel; allowed: "
                    f"{', '.join(CHANNELS)} (docs/architecture.md: a new channel is one module "
                    "and one entry of railslosh.excitation.CHANNELS)"
                )
