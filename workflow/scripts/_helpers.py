"""Shared by the rule scripts: running a script by hand, provenance, reading inputs.

Every script ends with::

    if __name__ == "__main__":
        if "snakemake" not in globals():  # run by hand: the rule's own inputs and params
            snakemake = mock_snakemake("gather", track="paper-path")
        main(snakemake)

so that ``python workflow/scripts/gather.py`` (from the working directory of the study,
usually the repository root) runs the job of that rule with the files and parameters
Snakemake would give it, after the same configuration checks.  Command-line arguments
override: ``python workflow/scripts/gather.py --configfile tests/configs/tiny.yaml
track=main-line``.  The idea is PyPSA-Eur's ``mock_snakemake`` (scripts/_helpers.py there).
"""

from __future__ import annotations

import json
import re
from pathlib import Path

SNAKEFILE = Path(__file__).resolve().parents[2] / "Snakefile"


def _parse_argv(argv):
    configfiles, wildcards = [], {}
    args = list(argv)
    while args:
        arg = args.pop(0)
        if arg in ("--configfile", "--configfiles"):
            while args and not args[0].startswith("--") and "=" not in args[0]:
                configfiles.append(args.pop(0))
        elif arg.startswith("--configfile="):
            configfiles.append(arg.split("=", 1)[1])
        elif "=" in arg and not arg.startswith("-"):
            key, _, value = arg.partition("=")
            wildcards[key] = value
        else:
            raise SystemExit(
                "usage: python workflow/scripts/<script>.py [--configfile FILE ...] "
                f"[WILDCARD=VALUE ...]; unexpected argument '{arg}'"
            )
    return configfiles, wildcards


def mock_snakemake(rule: str, *, configfiles=None, argv=None, **wildcards):
    """The ``snakemake`` object the rule's job would get: input, output, params, wildcards,
    threads, resources, log and the checked configuration.

    ``configfiles`` act like ``snakemake --configfile`` (default: config.yaml of the working
    directory); ``argv`` (default ``sys.argv[1:]``) may add ``--configfile FILE`` and
    ``WILDCARD=VALUE`` arguments, which win over the keyword arguments."""
    import logging
    import sys

    import snakemake.api  # noqa: F401  (first: snakemake.dag and .workflow import each other)
    from snakemake.dag import DAG
    from snakemake.iocontainers import Snakemake
    from snakemake.jobs import Job
    from snakemake.logging import LoggerManager
    from snakemake.settings.types import (
        ConfigSettings,
        DAGSettings,
        OutputSettings,
        ResourceSettings,
        StorageSettings,
        WorkflowSettings,
    )
    from snakemake.workflow import Workflow

    extra_files, extra_wildcards = _parse_argv(sys.argv[1:] if argv is None else argv)
    files = [Path(f) for f in [*(configfiles or []), *extra_files]]
    wildcards = {**wildcards, **extra_wildcards}
    workflow = Workflow(
        config_settings=ConfigSettings(configfiles=files),
        resource_settings=ResourceSettings(),
        workflow_settings=WorkflowSettings(),
        storage_settings=StorageSettings(),
        dag_settings=DAGSettings(rerun_triggers=[]),
        storage_provider_settings={},
        logger_manager=LoggerManager(logging.getLogger("snakemake"), OutputSettings()),
    )
    workflow.include(str(SNAKEFILE))
    workflow.global_resources = {}
    rule_ = workflow.get_rule(rule)
    missing = sorted(set(rule_.wildcard_names) - set(wildcards))
    if missing:
        raise SystemExit(
            f"rule {rule} needs the wildcards {', '.join(missing)} (e.g. track=paper-path)"
        )
    job = Job(rule_, DAG(workflow, rules=[rule_]), wildcards)
    smk = Snakemake(
        job.input,
        job.output,
        job.params,
        job.wildcards,
        job.threads,
        job.resources,
        job.log,
        workflow.config,
        rule,
        None,
    )
    for path in [*smk.log, *smk.output]:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
    return smk


def use_job_threads(snakemake) -> None:
    """The compiled kernels use the job's threads (at most numba's)."""
    import numba

    numba.set_num_threads(max(1, min(int(snakemake.threads), numba.config.NUMBA_NUM_THREADS)))


def job_name(snakemake) -> str:
    """``gather paper-path`` etc.: the rule and its wildcard values."""
    return " ".join([snakemake.rule, *map(str, dict(snakemake.wildcards.items()).values())])


def history(snakemake) -> str:
    """What the NetCDF ``history`` attribute says made the file."""
    wildcards = ", ".join(f"{k}={v}" for k, v in dict(snakemake.wildcards.items()).items())
    return f"railslosh workflow, rule {snakemake.rule}" + (f" ({wildcards})" if wildcards else "")


def provenance(ds, **slices) -> dict:
    """The configuration slices that made a file: those recorded in ``ds`` (an input's
    ``configuration`` attribute) and the rule's own."""
    out = (
        json.loads(ds.attrs["configuration"])
        if ds is not None and "configuration" in ds.attrs
        else {}
    )
    out.update(slices)
    return out


class Unreadable(Exception):
    """An input file that cannot be read (truncated or corrupt); it has been deleted."""

    def __init__(self, path, reason):
        super().__init__(f"{path} ({reason})")
        self.path, self.reason = str(path), reason


def read_netcdf(path, *, drop=(), load=True):
    """An input NetCDF file, loaded into memory (``load=False``: opened lazily; close it).

    An unreadable (truncated, corrupt) file is deleted and raised as :class:`Unreadable`;
    :func:`unreadable_error` turns that into the one-line error of the job, and a plain
    rerun of Snakemake rebuilds the file (every result file is a target of `all`)."""
    import xarray as xr

    try:
        ds = xr.open_dataset(path)
        if not load:
            return ds
        with ds:
            return ds.drop_vars(list(drop), errors="ignore").load()
    except (OSError, RuntimeError, ValueError) as exc:
        Path(path).unlink(missing_ok=True)
        reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        reason = re.sub(r":\s*'[^']*'$", "", reason)  # netCDF4 appends the path
        raise Unreadable(path, reason) from None


def unreadable_error(files):
    """One UserError for one or more :class:`Unreadable` inputs."""
    from railslosh.errors import UserError

    files = list(files)
    if len(files) == 1:
        return UserError(
            f"{files[0].path} is unreadable (truncated or corrupt: {files[0].reason}); "
            "deleted it: rerun snakemake to rebuild it"
        )
    return UserError(
        f"{len(files)} files are unreadable (truncated or corrupt): "
        f"{', '.join(f.path for f in files)}; deleted them: rerun snakemake to rebuild them"
    )
