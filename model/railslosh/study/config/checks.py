"""Study configuration: read it, fill in the defaults and check every key and value.

:func:`validate_study` is called by the workflow when the DAG is built, before any job runs.
It raises :class:`StudyConfigError` (a :class:`railslosh.errors.UserError`) with one line
that names the key and says what is allowed, e.g.
``fixed.fil_level: unknown parameter; did you mean fill_level? ...``.

First every number of the configuration is finite (:mod:`railslosh.study.config.values`:
NaN and inf refused wherever they are, naming the key); then two layers:

1. the JSON schema of the workflow (``workflow/schemas/config.schema.yaml``): known keys,
   types, enumerations and the defaults, reported as ``key.path: problem`` instead of the
   whole schema;
2. what a schema cannot say: parameter names and their allowed ranges (from the library's
   registry), distribution supports inside those ranges, Sobol design sizes, station step and
   segment length, track files and names that are safe as file names and wildcards, the
   model keys the analyses need;

and last the study's size against the machine (:mod:`railslosh.study.config.size`).

The module is light on purpose (the DAG is parsed for every Snakemake run and, on a
cluster, for every job): it imports no numpy, scipy or xarray itself; the parameter registry
and jsonschema are imported when a configuration is checked.
"""

from __future__ import annotations

import copy
import re
from collections.abc import Mapping
from pathlib import Path

from railslosh.errors import UserError
from railslosh.study.config.irregularity import check_irregularity
from railslosh.study.config.sampling import check_sampling, runs_per_base
from railslosh.study.config.size import check_size
from railslosh.study.config.tracks import (  # noqa: F401  (re-exported)
    RESERVED_TRACK_NAMES,
    TRACK_NAME,
    TRACK_SUFFIXES,
    check_speed_rule,
    check_tracks,
    scenario_pairs,
    track_entries,
    track_irregularities,
    track_names,
)
from railslosh.study.config.values import check_finite, check_folders, check_model
from railslosh.study.config.values import key_path as _path

__all__ = [
    "MAX_DS",
    "StudyConfigError",
    "check_schema",
    "load_yaml",
    "n_chunks",
    "n_runs",
    "scenario_pairs",
    "track_entries",
    "track_irregularities",
    "track_names",
    "validate_study",
]

#: largest station step (m): the curves of real tracks need a few metres at most
MAX_DS = 5.0
#: study names that would collide with the paper reproduction's reports
RESERVED_STUDY_NAMES = ("paper", "paper-reproduction")
#: normal distributions are unbounded: mean +- this many sd must lie in the allowed range
NORMAL_SPAN_SD = 6.0

#: keys of each distribution, in the order SALib takes them (railslosh.study.design.DISTRIBUTIONS)
DISTRIBUTION_KEYS = {
    "uniform": ("low", "high"),
    "loguniform": ("low", "high"),
    "normal": ("mean", "sd"),
    "truncnormal": ("low", "high", "mean", "sd"),
    "triangular": ("low", "high", "peak"),
}


class StudyConfigError(UserError):
    """A study configuration that cannot run; the message names the key."""


def inputs() -> dict:
    """Every quantity a study can sample or fix: the registry
    :data:`railslosh.quantities.inputs.INPUTS` (name -> spec with ``unit``, ``allowed()``,
    ``check(value)``)."""
    from railslosh.quantities.inputs import INPUTS

    return INPUTS


def output_reference(quantity: str) -> str | None:
    """The reference cargo an output needs (``sloshing_effect_damped`` -> ``damped``)."""
    from railslosh.quantities import outputs

    for spec in outputs.comparisons():
        for ref in outputs.REFERENCES:
            if quantity == f"{spec.name}_{ref}":
                return ref
    return None


# --- YAML ---------------------------------------------------------------------------------


def load_yaml(path) -> dict:
    """Read a configuration file; a syntax error or a repeated key names the file and line."""
    import yaml

    class _Loader(yaml.SafeLoader):
        pass

    def _mapping(loader, node, deep=False):
        seen = {}
        for key_node, _ in node.value:
            key = loader.construct_object(key_node, deep=deep)
            if key in seen:
                raise StudyConfigError(
                    f"{path}:{key_node.start_mark.line + 1}: key '{key}' appears twice (also on "
                    f"line {seen[key] + 1}); YAML would silently keep only the second"
                )
            seen[key] = key_node.start_mark.line
        return loader.construct_mapping(node, deep=deep)

    _Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _mapping)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise StudyConfigError(f"{path}: no such configuration file") from None
    except UnicodeDecodeError as exc:
        raw = Path(path).read_bytes()[: exc.start]
        line = raw.count(b"\n") + 1
        col = exc.start - (raw.rfind(b"\n") + 1) + 1
        raise StudyConfigError(
            f"{path}:{line}:{col}: not UTF-8 text (byte 0x{exc.object[exc.start]:02x}; a "
            "Latin-1 or Windows-1252 file?): save the configuration as UTF-8"
        ) from None
    except OSError as exc:
        raise StudyConfigError(
            f"{path}: cannot read the configuration file ({exc.strerror or exc})"
        ) from None
    try:
        data = yaml.load(text, Loader=_Loader)  # noqa: S506 - a SafeLoader subclass
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = f"{path}:{mark.line + 1}:{mark.column + 1}" if mark else str(path)
        what = ", ".join(str(p) for p in (exc.context, exc.problem) if p)
        opened = exc.context_mark
        if opened is not None and mark is not None and opened.line != mark.line:
            what += f" (the {str(exc.context).rsplit(' ', 1)[-1]} began on line {opened.line + 1})"
        raise StudyConfigError(f"{where}: YAML syntax error: {what}") from None
    except yaml.YAMLError as exc:
        raise StudyConfigError(f"{path}: YAML syntax error: {exc}") from None
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise StudyConfigError(
            f"{path}: a study configuration is a mapping of keys (study, tracks, parameters, ...), "
            f"got a {type(data).__name__}"
        )
    return data


# --- schema -------------------------------------------------------------------------------


_TYPE_NAMES = {
    "integer": "an integer",
    "number": "a number",
    "string": "a string",
    "boolean": "true or false",
    "object": "a mapping",
    "array": "a list",
    "null": "null",
}


def _describe(value) -> str:
    if isinstance(value, bool):
        return f"{str(value).lower()} (a boolean)"
    if isinstance(value, str):
        return f"'{value}' (text)"
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list):
        return "a list"
    if value is None:
        return "null"
    return repr(value)


def _schema_message(error) -> str:
    where = _path(error.absolute_path)
    prefix = f"{where}: " if where else ""
    v = error.validator
    if v == "additionalProperties" and error.validator_value is False:
        known = list(error.schema.get("properties", {}))
        extra = [k for k in error.instance if k not in known]
        name = f"{where}.{extra[0]}" if where else str(extra[0])
        return f"{name}: unknown key; allowed: {', '.join(known)}"
    if v == "required":
        missing = [k for k in error.validator_value if k not in error.instance]
        return f"{prefix}missing key '{missing[0]}'" if where else f"missing key '{missing[0]}'"
    if v == "enum":
        values = [str(x) for x in error.validator_value]
        allowed = ", ".join(values)
        if len(allowed) > 240:  # a long list (the output quantities): the closest names
            import difflib

            close = difflib.get_close_matches(str(error.instance), values, n=4, cutoff=0.3)
            allowed = (
                f"the {len(values)} allowed values (closest: {', '.join(close) or values[0]}; "
                "all in workflow/schemas/config.schema.yaml)"
            )
        return f"{prefix}{error.instance!r} is not one of {allowed}"
    if v == "type":
        types = (
            error.validator_value
            if isinstance(error.validator_value, list)
            else [error.validator_value]
        )
        want = " or ".join(_TYPE_NAMES.get(t, t) for t in types)
        hint = ""
        if isinstance(error.instance, str) and re.fullmatch(
            r"[-+]?[\d.]+[eE][-+]?\d+", error.instance.strip()
        ):
            hint = " (YAML reads 3.5e6 as text: write 3.5e+6)"
        elif len(error.absolute_path) == 2 and error.absolute_path[0] == "parameters":
            hint = " (a value that is not sampled goes under fixed:)"
        return f"{prefix}needs {want}, got {_describe(error.instance)}{hint}"
    if v == "pattern":
        return (
            f"{prefix}{error.instance!r} may only contain letters, digits, '_' and '-'"
            if error.validator_value == "^[A-Za-z0-9_-]+$"
            else f"{prefix}{error.instance!r} does not match {error.validator_value}"
        )
    if v in ("minimum", "exclusiveMinimum", "maximum", "exclusiveMaximum"):
        rel = {"minimum": ">=", "exclusiveMinimum": ">", "maximum": "<=", "exclusiveMaximum": "<"}[
            v
        ]
        return f"{prefix}must be {rel} {error.validator_value:g}, got {error.instance!r}"
    if v in ("minItems", "minProperties"):
        return f"{prefix}needs at least {error.validator_value} entries"
    if v == "uniqueItems":
        return f"{prefix}lists an entry twice"
    return prefix + error.message.splitlines()[0]


def _fill_defaults(instance, schema) -> None:
    """Fill in the schema's ``default`` values, recursively (also inside list items)."""
    if isinstance(instance, dict):
        props = schema.get("properties", {})
        for key, sub in props.items():
            if key not in instance and "default" in sub:
                instance[key] = copy.deepcopy(sub["default"])
        for key, value in instance.items():
            sub = props.get(key, schema.get("additionalProperties"))
            if isinstance(sub, dict):
                _fill_defaults(value, sub)
    elif isinstance(instance, list) and isinstance(schema.get("items"), dict):
        for value in instance:
            _fill_defaults(value, schema["items"])


def check_schema(config: Mapping, schema) -> dict:
    """Check ``config`` against the JSON schema (a mapping or a YAML file) and return a copy
    with the schema's defaults filled in; the first problem is raised as one line."""
    import jsonschema

    if not isinstance(schema, Mapping):
        import yaml

        schema = yaml.safe_load(Path(schema).read_text(encoding="utf-8"))
    schema = with_registries(schema)
    if not isinstance(config, Mapping):
        raise StudyConfigError(
            f"the configuration must be a mapping of keys, got {_describe(config)}"
        )
    cls = jsonschema.validators.validator_for(schema)
    errors = list(cls(schema).iter_errors(config))
    if errors:
        # the shallowest error first: an unknown top-level key before what lies below it
        error = min(errors, key=lambda e: (len(e.absolute_path), list(map(str, e.absolute_path))))
        raise StudyConfigError(_schema_message(error))
    out = copy.deepcopy(dict(config))
    _fill_defaults(out, schema)
    return out


def with_registries(schema: Mapping) -> dict:
    """The schema with the enums whose source is a registry taken from it: the sampling
    methods (:data:`railslosh.study.methods.METHODS`); the schema file's list is its
    documentation (tests/quantities/test_registries.py says which is the source)."""
    from railslosh.study.methods import METHODS

    out = copy.deepcopy(dict(schema))
    method = out["properties"]["sampling"]["properties"]["method"]
    method["enum"] = list(METHODS)
    return out


# --- semantic checks ----------------------------------------------------------------------


def _fail(message: str):
    raise StudyConfigError(message)


def _unknown(where: str, name: str, registry) -> str:
    """'unknown parameter', with the nearest names if there are any, else all of them."""
    import difflib

    near = difflib.get_close_matches(name, list(registry), n=3, cutoff=0.6)
    if near:
        return (f"{where}: unknown parameter; did you mean {' or '.join(near)}? (all names: "
                "the parameter table of docs/model.md, and speed_kmh, damage_exponent and the "
                "factors of docs/workflow.md)")  # fmt: skip
    return f"{where}: unknown parameter; allowed: {', '.join(registry)}"


def _in_range(where: str, name: str, spec, value) -> None:
    try:
        spec.check(float(value))
    except UserError:
        unit = "" if spec.unit == "1" else f" {spec.unit}"
        _fail(
            f"{where}: {float(value):g}{unit} is outside the allowed range of {name} "
            f"{spec.allowed()}"
        )


def _check_parameter(name: str, spec: Mapping, registry: Mapping, where: str) -> None:
    if name not in registry:
        _fail(_unknown(where, name, registry))
    reg = registry[name]
    dist = spec.get("distribution", "uniform")
    keys = DISTRIBUTION_KEYS[dist]
    missing = [k for k in keys if k not in spec]
    if missing:
        _fail(
            f"{where}: distribution {dist} needs {', '.join(keys)} (missing {', '.join(missing)})"
        )
    unused = [k for k in spec if k not in (*keys, "distribution", "unit")]
    if unused:
        _fail(f"{where}.{unused[0]}: not used by distribution {dist} (it takes {', '.join(keys)})")
    unit = spec.get("unit")
    if unit is not None and str(unit).replace(" ", "") != reg.unit.replace(" ", ""):
        _fail(
            f"{where}.unit: '{unit}' is not the unit of {name} ({reg.unit}); "
            f"give the values in {reg.unit}"
        )
    v = {k: float(spec[k]) for k in keys}
    if "low" in v and not v["low"] < v["high"]:
        _fail(f"{where}: needs low < high, got low = {v['low']:g} and high = {v['high']:g}")
    if dist == "loguniform" and v["low"] <= 0:
        _fail(f"{where}.low: loguniform needs low > 0, got {v['low']:g}")
    if dist == "triangular" and not v["low"] <= v["peak"] <= v["high"]:
        _fail(
            f"{where}.peak: {v['peak']:g} is not between low = {v['low']:g} "
            f"and high = {v['high']:g}"
        )
    if dist == "normal":
        lo, hi = v["mean"] - NORMAL_SPAN_SD * v["sd"], v["mean"] + NORMAL_SPAN_SD * v["sd"]
        for bound in (lo, hi):
            try:
                reg.check(bound)
            except UserError:
                _fail(
                    f"{where}: normal(mean {v['mean']:g}, sd {v['sd']:g}) reaches outside the "
                    f"allowed range of {name} {reg.allowed()} "
                    f"(mean +- {NORMAL_SPAN_SD:g} sd = {lo:g}..{hi:g}); "
                    "use truncnormal with low and high inside the range"
                )
        return
    _in_range(f"{where}.low", name, reg, v["low"])
    _in_range(f"{where}.high", name, reg, v["high"])


def _check_geometry(cfg: Mapping) -> None:
    ds = float(cfg["track_options"]["ds"])
    if ds > MAX_DS:
        _fail(
            f"track_options.ds = {ds:g} m: the station step must be at most {MAX_DS:g} m "
            "(the curves and transitions of a track need a fine grid)"
        )
    seg = float(cfg["model"]["segment_length"])
    steps = seg / ds
    if abs(steps - round(steps)) > 1e-9 * max(1.0, steps) or round(steps) < 1:
        _fail(
            f"model.segment_length = {seg:g} m must be a whole multiple of "
            f"track_options.ds = {ds:g} m"
        )


def _check_outputs(cfg: Mapping) -> None:
    seen: dict[str, int] = {}
    refs = cfg["model"]["references"]
    for i, spec in enumerate(cfg["outputs"]):
        q = spec["quantity"]
        need = output_reference(q)
        if need and need not in refs:
            _fail(
                f"outputs[{i}]: {q} needs the reference cargo '{need}' in model.references "
                f"(now {refs})"
            )
        name = f"{'log_' if spec['transform'] == 'log' else ''}{q}_{spec['rail']}"
        if name in seen:
            _fail(f"outputs[{i}]: the same output as outputs[{seen[name]}] ({name})")
        seen[name] = i


def _check_report(cfg: Mapping) -> None:
    """report.lines: names of the study's tracks; no track may be named 'network' (the
    network's folder, results/<study>/network)."""
    names = list(track_names(cfg))
    if "network" in names and len(names) > 1:
        _fail(
            "tracks: a track named 'network' clashes with the network's results folder "
            "(results/<study>/network); give it another name"
        )
    report = cfg.get("report", {})
    for i, name in enumerate(report.get("lines", [])):
        if name not in names:
            _fail(
                f"report.lines[{i}]: '{name}' is not a track of the study; its tracks are: "
                + ", ".join(names)
            )


def validate_study(config: Mapping, schema=None) -> dict:
    """The resolved study configuration (defaults filled in), or :class:`StudyConfigError`.

    ``schema`` is the workflow's JSON schema (a mapping or a path); without it ``config``
    must already carry every default (e.g. a resolved configuration)."""
    check_finite(config, _fail)
    cfg = check_schema(config, schema) if schema is not None else copy.deepcopy(dict(config))
    check_folders(cfg, _fail)
    if cfg["study"] in RESERVED_STUDY_NAMES:
        _fail(
            f"study: '{cfg['study']}' is the name of the paper reproduction's report; "
            "choose another"
        )
    registry = inputs()
    sampled = cfg["parameters"]
    for name, spec in sampled.items():
        _check_parameter(name, spec, registry, f"parameters.{name}")
    if len(sampled) < 2:
        _fail("parameters: a sensitivity study needs at least two sampled parameters")
    for name, value in cfg["fixed"].items():
        where = f"fixed.{name}"
        if name not in registry:
            _fail(_unknown(where, name, registry))
        if name in sampled:
            _fail(
                f"{where}: {name} is also sampled under parameters; fix it or sample it, not both"
            )
        _in_range(where, name, registry[name], value)
    check_irregularity(cfg, sampled, _fail)
    check_sampling(cfg["sampling"], _fail)
    check_tracks(cfg, _fail)
    check_speed_rule(cfg, _fail)
    _check_geometry(cfg)
    check_model(cfg, _fail)
    check_size(cfg, _fail)
    _check_outputs(cfg)
    _check_report(cfg)
    if cfg["paper"]["enabled"]:
        track = Path(cfg["paper"]["track"])
        if not track.is_file():
            _fail(f"paper.track: file '{track}' does not exist (or set paper.enabled: false)")
    return cfg


# --- derived numbers (what the DAG needs) ---------------------------------------------------


def n_runs(cfg: Mapping) -> int:
    """Runs of the design (as :func:`railslosh.study.design.n_runs_of`, without numpy)."""
    return int(cfg["sampling"]["n"]) * runs_per_base(cfg)


def n_chunks(cfg: Mapping) -> int:
    """Simulate jobs per track (as :func:`railslosh.study.design.n_chunks`)."""
    return -(-n_runs(cfg) // int(cfg["chunk_size"]))


def main(argv=None) -> int:
    """``python -m railslosh.study.config FILE [--schema SCHEMA]``: check a study configuration
    without Snakemake (a YAML syntax error names the file and line)."""
    import argparse
    import sys

    p = argparse.ArgumentParser(prog="python -m railslosh.study.config", description=main.__doc__)
    p.add_argument("file", help="study configuration (YAML)")
    p.add_argument(
        "--schema",
        default="workflow/schemas/config.schema.yaml",
        help="the workflow's schema (default: %(default)s, from the repository root)",
    )
    args = p.parse_args(argv)
    try:
        cfg = validate_study(load_yaml(args.file), args.schema)
    except UserError as exc:
        print(f"railslosh: configuration error: {exc}", file=sys.stderr)
        return 1
    from railslosh.memory import size
    from railslosh.study.config.size import study_size

    est = study_size(cfg)
    print(
        f"{args.file}: study '{cfg['study']}', {len(track_entries(cfg))} tracks, "
        f"{len(cfg['parameters'])} "
        f"parameters, {n_runs(cfg)} runs and {n_chunks(cfg)} simulate jobs per track; "
        f"largest job ~{size(est['memory'][0])} of memory ({est['memory'][1]}), "
        f"{est['steps']:.3g} run-stations"
    )
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
