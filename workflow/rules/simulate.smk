# Sampling, track preparation, chunked batch simulation and gathering.  Each rule gets only
# the configuration slices it uses (params), so that editing one slice reruns only the rules
# that depend on it.


rule sample:
    output:
        f"{RESULTS}/samples.nc",
    log:
        f"{LOGS}/sample.log",
    conda:
        "../envs/railslosh.yaml"
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        parameters=STUDY["parameters"],
        sampling=STUDY["sampling"],
    script:
        "../scripts/sample.py"


rule prepare_track:
    input:
        track_file,
    output:
        f"{RESULTS}/{{track}}/track.nc",
    log:
        f"{LOGS}/prepare_track/{{track}}.log",
    conda:
        "../envs/railslosh.yaml"
    resources:
        mem_mb=2000,
        runtime=10,
    params:
        options=track_options,
        irregularity=track_irregularity,
    script:
        "../scripts/prepare_track.py"


# A chunk's runs depend on the design only through its own rows.  The Sobol design of 2N
# starts with the design of N (SALib's scrambled Sobol sequence, the same seed), so each
# chunk's rows are drawn by a job of their own whose params are what the rows depend on (the
# parameters, the sampling section without n -- for Morris with n, its trajectories are not
# prefixes -- and the chunk's run range): raising sampling.n reruns the new and the changed
# (last, partial) chunks only.
rule design_chunk:
    output:
        f"{RESULTS}/design/{{chunk}}.nc",
    log:
        f"{LOGS}/design/{{chunk}}.log",
    conda:
        "../envs/railslosh.yaml"
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        design=design_key(),
        runs=chunk_runs,
    script:
        "../scripts/design_chunk.py"


rule simulate:
    input:
        design=f"{RESULTS}/design/{{chunk}}.nc",
        track=f"{RESULTS}/{{track}}/track.nc",
    output:
        f"{RESULTS}/{{track}}/chunks/{{chunk}}.nc",
    log:
        f"{LOGS}/simulate/{{track}}/{{chunk}}.log",
    # all chunks before the analyses: the tracks' analysis chains (gather, indices, field,
    # figures: each a few seconds, one after the other) then run side by side at the end,
    # instead of the last track's chain alone on one core
    priority: 1
    conda:
        "../envs/railslosh.yaml"
    threads: 1
    resources:
        mem_mb=4000,
        runtime=20,
    params:
        chunk_size=STUDY["chunk_size"],
        fixed=STUDY["fixed"],
        model=STUDY["model"],
        irregularity=track_irregularity,
    script:
        "../scripts/simulate.py"


rule gather:
    input:
        chunk_files,
    output:
        f"{RESULTS}/{{track}}/runs.nc",
    log:
        f"{LOGS}/gather/{{track}}.log",
    conda:
        "../envs/railslosh.yaml"
    resources:
        mem_mb=4000,
        runtime=10,
    params:
        n_runs=N_RUNS,
        sampling=STUDY["sampling"],
    script:
        "../scripts/gather.py"
