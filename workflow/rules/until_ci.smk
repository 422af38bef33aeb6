# Convergence-controlled sampling (sampling.until_ci, sampling.max_n; docs/workflow.md),
# included only when until_ci is set (its functions are in levels.smk).  The levels n, 2n,
# ..., max_n are unrolled: level n has its own samples.nc, runs.nc per track (the first runs
# of the chunks of the design of max_n, shared by all levels: the Sobol design of 2n starts
# with that of n), indices.nc per track and a decision (checkpoint level_ci: is the widest
# ST_conf below until_ci?).  Level 2n is planned only if level n did not meet the target and
# n < max_n; the study's samples.nc, runs.nc and indices.nc (and so its field, figures and
# report) are copies of those of the level where it stopped.


wildcard_constraints:
    n="|".join(str(n) for n in LEVELS),


# cheap steps run on the submitting node, not as cluster jobs
localrules:
    level_sample,
    level_gather,
    level_ci,
    stopped_samples,
    stopped_track,


# the study's files are those of the level where it stopped, not drawn or gathered anew
ruleorder: stopped_samples > sample
ruleorder: stopped_track > gather
ruleorder: stopped_track > indices


rule level_sample:
    output:
        f"{LEVEL}/samples.nc",
    log:
        f"{LOGS}/levels/{{n}}/sample.log",
    conda:
        "../envs/railslosh.yaml"
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        parameters=STUDY["parameters"],
        sampling=level_sampling,
    script:
        "../scripts/sample.py"


rule level_gather:
    input:
        level_chunk_files,
    output:
        f"{LEVEL}/{{track}}/runs.nc",
    log:
        f"{LOGS}/levels/{{n}}/gather/{{track}}.log",
    conda:
        "../envs/railslosh.yaml"
    resources:
        mem_mb=4000,
        runtime=10,
    params:
        n_runs=level_runs,
        prefix=True,  # the last chunk may hold runs of the next level
        sampling=level_sampling,
    script:
        "../scripts/gather.py"


rule level_indices:
    input:
        runs=f"{LEVEL}/{{track}}/runs.nc",
        samples=f"{LEVEL}/samples.nc",
    output:
        nc=f"{LEVEL}/{{track}}/indices.nc",
        csv=f"{LEVEL}/{{track}}/indices.csv",
    log:
        f"{LOGS}/levels/{{n}}/indices/{{track}}.log",
    conda:
        "../envs/railslosh.yaml"
    resources:
        mem_mb=2000,
        runtime=20,
    params:
        outputs=STUDY["outputs"],
        analysis=STUDY["analysis"],
    script:
        "../scripts/indices.py"


checkpoint level_ci:
    input:
        expand(f"{RESULTS}/levels/{{{{n}}}}/{{track}}/indices.nc", track=TRACKS),
    output:
        f"{LEVEL}/decision.json",
    log:
        f"{LOGS}/levels/{{n}}/decision.log",
    conda:
        "../envs/railslosh.yaml"
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        tracks=list(TRACKS),
        until_ci=STUDY["sampling"]["until_ci"],
    script:
        "../scripts/level_ci.py"


rule stopped_samples:
    input:
        stopped_file("samples.nc", per_track=False),
    output:
        f"{RESULTS}/samples.nc",
    log:
        f"{LOGS}/stopped/samples.log",
    conda:
        "../envs/railslosh.yaml"
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/stopped.py"


rule stopped_track:
    input:
        runs=stopped_file("runs.nc"),
        nc=stopped_file("indices.nc"),
        csv=stopped_file("indices.csv"),
    output:
        runs=f"{RESULTS}/{{track}}/runs.nc",
        nc=f"{RESULTS}/{{track}}/indices.nc",
        csv=f"{RESULTS}/{{track}}/indices.csv",
    log:
        f"{LOGS}/stopped/{{track}}.log",
    conda:
        "../envs/railslosh.yaml"
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/stopped.py"
