# railslosh: uncertainty and global-sensitivity study of the rail damage caused by
# sloshing liquid cargo.  The rules live in workflow/rules/, the scripts they call in
# workflow/scripts/, the library in model/railslosh/.  See docs/workflow.md.
#
# A study configuration is self-contained: `snakemake --configfile my.yaml` runs my.yaml
# alone (keys it omits take the schema's defaults); config.yaml, the default study, is read
# (in rules/common.smk) only when no --configfile is given.
from snakemake.utils import min_version

min_version("9.0")


include: "workflow/rules/common.smk"
include: "workflow/rules/recovery.smk"
include: "workflow/rules/simulate.smk"
include: "workflow/rules/analyse.smk"
include: "workflow/rules/paper.smk"


# sampling.until_ci: the levels n, 2n, ..., max_n of the design (docs/workflow.md)
if UNTIL_CI:

    include: "workflow/rules/levels.smk"
    include: "workflow/rules/until_ci.smk"


# result files that exist but are not whole (truncated, corrupt) are rebuilt
rebuild_invalid_results(
    study_targets() + (list(rules.paper.output) if paper_targets() else [])
)


onstart:
    remove_stale_temporaries()


# cheap steps run on the submitting node, not as cluster jobs
localrules:
    all,
    sample,
    design_chunk,
    gather,
    report,


rule all:
    default_target: True
    input:
        study_targets(),
        paper_targets(),
        stopping_targets,
