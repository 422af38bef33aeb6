# The study configuration, checked before any job runs (one line naming the key, see
# railslosh.study.config), and what the DAG derives from it: paths, tracks, chunks.
import re
import sys
from pathlib import Path

from railslosh.errors import UserError
from railslosh.study import config as study_config
from railslosh.study.methods import method_of
from railslosh.track import formats as track_formats
from railslosh.study.config import sampling as study_sampling

SCHEMA = Path(workflow.basedir) / "workflow" / "schemas" / "config.schema.yaml"


def _fail(message):
    sys.stderr.write(f"railslosh: configuration error: {message}\n")
    sys.exit(1)


def _resolved_study():
    """Read the study configuration, check it and fill in the defaults.

    `--configfile FILE` (Snakemake has read it already) replaces config.yaml, it is not
    merged into it; config.yaml in the working directory is the default study."""
    try:
        if workflow.overwrite_configfiles:
            for path in workflow.overwrite_configfiles:
                study_config.load_yaml(path)  # a repeated key: file and line
        elif not Path("config.yaml").is_file():
            _fail(
                f"no --configfile given and no config.yaml in {Path.cwd()}; run from the "
                "repository root or pass --configfile my-study.yaml"
            )
        else:
            study_config.load_yaml("config.yaml")  # a syntax error: file and line
            workflow.configfile("config.yaml")
        resolved = study_config.validate_study(config, SCHEMA)
    except UserError as exc:
        _fail(str(exc))
    config.clear()
    config.update(resolved)
    return resolved


STUDY = _resolved_study()
NAME = STUDY["study"]
RESULTS = f"{STUDY['results_dir']}/{NAME}"
LOGS = f"{RESULTS}/logs"
REPORTS = STUDY["reports_dir"]
TRACKS = study_config.track_names(STUDY)
# each track's irregularity spec (None: smooth), from the study's or the entry's section
TRACK_IRREGULARITY = study_config.track_irregularities(STUDY)
# each track's options (the study's track_options with the entry's own on top)
TRACK_OPTIONS = {e["name"]: e["options"] for e in study_config.track_entries(STUDY)}
# (smooth, irregular) tracks that run the same file: the report sets them side by side
SCENARIO_PAIRS = study_config.scenario_pairs(STUDY)
# the tracks with a place on the Earth (lon/lat input): they get segments.geojson
GEOGRAPHIC = study_config.geographic_tracks(STUDY)
# the tracks in local metres (rule field) and the geographic ones (rule field_geojson)
LOCAL_TRACKS = [t for t in TRACKS if t not in GEOGRAPHIC]
# a local track's georeference (tracks[i].origin), None for the others
TRACK_ORIGIN = study_config.track_origins(STUDY)
TRACK_LINE = study_config.track_lines(STUDY)
# the figures' formats: PNG, and an SVG copy of each with figures.svg
FIGURE_FORMATS = ["png", "svg"] if STUDY["figures"]["svg"] else ["png"]
SCENARIO_FIGURES = [
    f"{REPORTS}/{NAME}/scenarios-liquid_damping.{ext}"
    for ext in FIGURE_FORMATS
    if SCENARIO_PAIRS
]
N_RUNS = study_config.n_runs(STUDY)
# the design's levels n, 2n, ..., max_n (one, n, without sampling.until_ci) and its chunks
UNTIL_CI = STUDY["sampling"].get("until_ci") is not None
LEVELS = study_sampling.levels(STUDY)
CHUNKS = study_sampling.chunk_ranges(STUDY)
N_CHUNKS = len(CHUNKS)
FIGURES = ["indices", "convergence", "scatter", "profiles", "validity", "speed"]
# the maps and along-track figures of the field rule (docs/field.md)
FIELD_FIGURES = ["map-damage", "map-dominant", "along-track"]
# a study with several tracks is a network (docs/network.md): rule network's files, which
# the report's summary page reads, and the report's page of each line
NETWORK = len(TRACKS) > 1
NETWORK_FILES = (
    {
        f"net_{k}": f"{RESULTS}/network/{v}"
        for k, v in {
            "runs": "runs.nc",
            "indices": "indices.nc",
            "hotspots": "hotspots.csv",
            "lines": "lines.csv",
            "map": "map.png",
        }.items()
    }
    if NETWORK
    else {}
)
LINE_PAGES = [f"{REPORTS}/{NAME}/lines/{t}.md" for t in TRACKS] if NETWORK else []
NETWORK_TARGETS = (
    [
        f"{RESULTS}/network/{f}"
        for f in (
            "runs.nc",
            "indices.nc",
            "indices.csv",
            "hotspots.csv",
            "hotspots.md",
            "lines.csv",
            "segments.geojson",
            "map.png",
        )
    ]
    + LINE_PAGES
    if NETWORK
    else []
)


wildcard_constraints:
    track="|".join(re.escape(t) for t in TRACKS),
    chunk="|".join(f"{c:04d}" for c in range(N_CHUNKS)),


def one_of(names):
    """A wildcard regex matching exactly these names (none: nothing)."""
    return "|".join(re.escape(n) for n in names) or "(?!)"


def track_file(wildcards):
    return TRACKS[wildcards.track]


def track_irregularity(wildcards):
    return TRACK_IRREGULARITY[wildcards.track]


def track_options(wildcards):
    return TRACK_OPTIONS[wildcards.track]


def chunk_files(wildcards):
    return expand(
        f"{RESULTS}/{{track}}/chunks/{{chunk:04d}}.nc",
        track=wildcards.track,
        chunk=range(N_CHUNKS),
    )


def design_key():
    """What the rows of a chunk depend on (the rerun trigger of `simulate`)."""
    sampling = dict(STUDY["sampling"])
    if method_of(sampling).NESTED:  # the rows do not depend on n (design_rows)
        sampling.pop("n")
    for key in study_sampling.STOPPING_KEYS:
        sampling.pop(key, None)
    return {"parameters": STUDY["parameters"], "sampling": sampling}


def chunk_runs(wildcards):
    """The run range [start, stop) of a chunk."""
    return list(CHUNKS[int(wildcards.chunk)])


def study_figure(fig, caption, kind):
    """One PNG of the figures rule, shown in `snakemake --report` under its track."""
    return report(
        f"{REPORTS}/{NAME}/{{track}}-{fig}.png",
        caption=caption,
        category="Track {track}",
        subcategory=kind,
        labels={"figure": fig.replace("-", " ")},
    )


def plan_kind(track):
    """The kind of plan view of a track, which the maps' captions name: geographic for a
    track read from a file in lon/lat (GeoJSON: maps north up), else local (the plan is
    integrated from the curvature; a track with an origin too: its maps stay local)."""
    geographic = track_formats.is_geographic(TRACKS[track])
    return "geographic" if geographic else "local"


def figure_tracks():
    """The tracks whose figures the report shows: every track of a one-track study; in a
    network, the report.figure_lines first lines of network/lines.csv (by P(worst on
    network), then the 95 % relative damage; the network checkpoint's output) and those of
    report.lines, in the study's order (docs/network.md)."""
    if not NETWORK:
        return list(TRACKS)
    import csv

    with open(checkpoints.network.get().output.lines, newline="") as f:
        rows = list(csv.DictReader(f))

    def key(row):
        def num(v):
            try:
                x = float(v)
            except ValueError:
                return float("-inf")
            return x if x == x else float("-inf")  # NaN last

        return (-num(row["p_worst"]), -num(row["max_p95"]))

    ranked = [r["track"] for r in sorted(rows, key=key)]
    want = set(ranked[: STUDY["report"]["figure_lines"]]) | set(
        STUDY["report"]["lines"]
    )
    return [t for t in TRACKS if t in want]


def static_figure_tracks():
    """The tracks whose figures are targets of `all` when the DAG is built: every track of
    a one-track study; in a network, report.lines and the tracks that have figures already
    (so that a damaged one is found and rebuilt); the ranking's top come with the report.
    """
    if not NETWORK:
        return list(TRACKS)
    have = {
        t for t in TRACKS if Path(f"{REPORTS}/{NAME}/{t}-{FIGURES[0]}.png").is_file()
    }
    return [t for t in TRACKS if t in have or t in STUDY["report"]["lines"]]


def study_targets():
    """Every result file of the study: a missing one is rebuilt by a plain `snakemake`."""
    per_track = [
        "track.nc",
        "runs.nc",
        "indices.nc",
        "indices.csv",
        "field.nc",
        "segments.csv",
    ]
    # with sampling.until_ci the chunks are those of the levels up to where it stopped
    # (stopping_targets, workflow/rules/levels.smk)
    chunks = [] if UNTIL_CI else range(N_CHUNKS)
    per_track += [f"chunks/{c:04d}.nc" for c in chunks]
    return [
        f"{RESULTS}/samples.nc",
        *[f"{RESULTS}/design/{c:04d}.nc" for c in chunks],
        *expand(f"{RESULTS}/{{track}}/{{name}}", track=TRACKS, name=per_track),
        *expand(f"{RESULTS}/{{track}}/segments.geojson", track=GEOGRAPHIC),
        *expand(
            f"{REPORTS}/{NAME}/{{track}}-{{fig}}.{{ext}}",
            track=static_figure_tracks(),
            fig=FIGURES + FIELD_FIGURES,
            ext=FIGURE_FORMATS,
        ),
        *SCENARIO_FIGURES,
        *NETWORK_TARGETS,
        f"{REPORTS}/{NAME}.md",
        f"{REPORTS}/{NAME}/conclusions.html",
    ]


# railslosh.io.atomic writes <dir>/.<name>.<8 random characters><suffix>, then renames it
_TEMPORARY = re.compile(r"^\..+\.[a-z0-9_]{8}(\.[A-Za-z0-9]+)?$")


def remove_stale_temporaries():
    """Delete the temporary files of writes that an interrupted run (kill -9, power loss)
    left behind in this study's folders.  Runs at the start of a run, under Snakemake's
    lock, so no job of this study is writing."""
    tops = [Path(RESULTS), Path(REPORTS) / NAME]
    stale = [p for top in tops if top.is_dir() for p in top.rglob(".*") if p.is_file()]
    stale += list(Path(REPORTS).glob(f".{NAME}.md.*"))
    for path in stale:
        if _TEMPORARY.match(path.name):
            path.unlink(missing_ok=True)


def stopping_decisions(wildcards):
    """The decisions of the levels up to where sampling.until_ci stopped (none without)."""
    return level_decisions() if UNTIL_CI else []


def stopping_targets(wildcards):
    """The files of the levels up to where sampling.until_ci stopped (none without)."""
    return level_targets() if UNTIL_CI else []


def paper_targets():
    if not STUDY["paper"]["enabled"]:
        return []
    return [f"{REPORTS}/paper-reproduction.md"]
