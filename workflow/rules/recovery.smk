# Locks no other run can take, and recovery after an interrupted run.  Snakemake's lock
# (.snakemake/locks, or the lock rows of --persistence-backend db) outlives a kill -9 or a
# power loss, and at the end of a run Snakemake removes every lock of the folder, those of a
# run still going beside it too.  workflow/scripts/_runlocks.py replaces that lock: each run
# records its process (host, PID, start time) and the locks it took in
# .snakemake/railslosh-runs/, removes only its own at its end, clears those of a run whose
# process is provably gone (one line says so), and refuses, in one line, a run whose files a
# live run holds.  See "Interrupted runs and runs side by side" in docs/workflow.md.
import importlib.util as _importlib_util


def _load_runlocks():
    path = Path(workflow.basedir) / "workflow" / "scripts" / "_runlocks.py"
    spec = _importlib_util.spec_from_file_location("railslosh_runlocks", path)
    runlocks = _importlib_util.module_from_spec(spec)
    spec.loader.exec_module(runlocks)
    return runlocks


RUNLOCKS = _load_runlocks()
RUNLOCKS.install(NAME)


def invalid_results(files):
    """The result files that exist but are not whole (a truncated GeoJSON, PNG, SVG, CSV or
    Markdown report, see railslosh.io.check), one line each."""
    from railslosh.io.check import CHECKED, problem

    study_report = f"{REPORTS}/{NAME}.md"
    bad = []
    for path in files:
        if not str(path).endswith(CHECKED) or not Path(path).is_file():
            continue
        last = ("## Configuration", "```\n") if path == study_report else (None, None)
        why = problem(path, last_section=last[0], ends_with=last[1])
        if why:
            sys.stderr.write(f"railslosh: {path} is invalid ({why}); rebuilding it\n")
            bad.append(str(path))
    return bad


def rebuild_invalid_results(files):
    """Result files that are not whole rerun the jobs that make them.

    No job reads these files, so unlike a NetCDF input (read_netcdf in _helpers.py) nothing
    else would notice.  They are added to --forcerun (not deleted: a dry run shows the jobs)
    when the run starts, in a plain run (no targets but `all`) of the main process."""
    if not workflow.is_main_process:
        return

    def force_invalid(settings):
        if set(settings.targets) <= {"all"}:
            bad = invalid_results(files)
            if bad:
                settings.forcerun = frozenset(set(settings.forcerun) | set(bad))

    RUNLOCKS.before_execute(workflow, force_invalid)
