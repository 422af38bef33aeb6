"""The checks of a study configuration's ``irregularity`` sections and its factors (part of
:func:`railslosh.study.config.validate_study`; imports nothing heavy).

A study has one ``irregularity`` section for all its tracks, and a track entry may carry its
own (:mod:`railslosh.study.config.tracks`).  The irregularity factors
(``irregularity_class``, ``irregularity_seed``, ``irregularity_scale``) act on the irregular
tracks and have no effect on the smooth ones (their indices there are zero).
"""

from __future__ import annotations

from railslosh.study.config.tracks import track_entries

FACTORS = ("irregularity_class", "irregularity_seed", "irregularity_scale")


def _check_spec(irr, where: str, sampled, fail) -> None:
    if irr["spectrum"] == "fra" and "level" in irr:
        fail(f"{where}.level: the FRA spectra take a class (1-6), not a level")
    if irr["spectrum"] == "erri" and ("class" in irr or "irregularity_class" in sampled):
        what = "class" if "class" in irr else "class (irregularity_class is sampled)"
        fail(f"{where}.{what}: the ERRI spectra take a level (low, high), not a class")
    if irr["spectrum"] == "fra" and "class" not in irr and "irregularity_class" not in sampled:
        fail(f"{where}.class: give the FRA class (1-6) or sample irregularity_class")
    if irr["spectrum"] == "erri" and "level" not in irr:
        fail(f"{where}.level: give the ERRI level (low or high)")
    lo, hi = irr["band"]
    if not lo < hi:
        fail(f"{where}.band: [{lo:g}, {hi:g}] needs the shorter wavelength first")


def check_irregularity(cfg, sampled, fail) -> None:
    """``fail(message)`` for an irregularity factor without any irregular track, or a section
    that does not fit its spectrum (FRA: a class; ERRI: a level; the band's order)."""
    irregular = [n for n in FACTORS if n in sampled or n in cfg["fixed"]]
    specs = []
    if cfg.get("irregularity"):
        specs.append(("irregularity", cfg["irregularity"]))
    resolved = {e["entry"]: e for e in track_entries(cfg)}  # (a network gives several)
    for i, entry in enumerate(cfg["tracks"]):
        if isinstance(entry, dict) and entry.get("irregularity"):
            specs.append((f"tracks[{i}].irregularity", resolved[i]["irregularity"]))
    if irregular and not specs:
        fail(
            f"parameters.{irregular[0]}: needs an irregularity section (e.g. irregularity: "
            "{spectrum: fra, class: 4}) or a track with one; allowed spectra: fra, erri"
        )
    for where, irr in specs:
        _check_spec(irr, where, sampled, fail)
