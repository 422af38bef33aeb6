# The functions of convergence-controlled sampling (sampling.until_ci; the rules are in
# until_ci.smk, docs/workflow.md): the levels' sampling, runs and chunks, and where the
# doubling of n stops (a checkpoint per level).
import json

LEVEL = f"{RESULTS}/levels/{{n}}"


def level_sampling(wildcards):
    return study_sampling.level_sampling(STUDY, int(wildcards.n))


def level_runs(wildcards):
    return int(wildcards.n) * study_sampling.runs_per_base(STUDY)


def level_chunk_files(wildcards):
    """The chunks that hold the runs of a level: the first ones, shared by all levels."""
    count = study_sampling.level_chunks(STUDY, int(wildcards.n))
    return [f"{RESULTS}/{wildcards.track}/chunks/{c:04d}.nc" for c in range(count)]


def _met(path):
    """Whether a level's decision (a small JSON file) met the target."""
    try:
        return bool(json.loads(Path(path).read_text())["met"])
    except (OSError, ValueError, KeyError):
        Path(path).unlink(missing_ok=True)
        sys.stderr.write(
            f"railslosh: {path} is unreadable; deleted it: rerun snakemake to rebuild it\n"
        )
        sys.exit(1)


def level_decisions():
    """The decisions of n, 2n, ... up to the level where the study stops: the first that met
    until_ci, or max_n.  Each is a checkpoint: a level not yet decided is planned (with the
    levels it needs) and the DAG is re-evaluated when its decision is known."""
    files = []
    for n in LEVELS:
        files.append(checkpoints.level_ci.get(n=str(n)).output[0])
        if n == LEVELS[-1] or _met(files[-1]):
            break
    return files


def stopped_file(name, per_track=True):
    """The file `name` (of the track) of the level where the study stopped."""

    def path(wildcards):
        folder = Path(level_decisions()[-1]).parent
        return str(folder / wildcards.track / name if per_track else folder / name)

    return path


def level_targets():
    """Every file of the levels up to where the study stopped, their chunks and designs:
    targets of `all`, so that a plain rerun rebuilds a missing one (and what follows).
    """
    decisions = level_decisions()
    stop = int(Path(decisions[-1]).parent.name)
    files = list(decisions)
    for n in LEVELS[: LEVELS.index(stop) + 1]:
        files.append(f"{RESULTS}/levels/{n}/samples.nc")
        files += expand(
            f"{RESULTS}/levels/{n}/{{track}}/{{name}}",
            track=TRACKS,
            name=["runs.nc", "indices.nc", "indices.csv"],
        )
    chunks = range(study_sampling.level_chunks(STUDY, stop))
    files += [f"{RESULTS}/design/{c:04d}.nc" for c in chunks]
    files += expand(f"{RESULTS}/{{track}}/chunks/{{c:04d}}.nc", track=TRACKS, c=chunks)
    return files
