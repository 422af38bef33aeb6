# The workflow profile Snakemake (>= 8) loads by itself: `profiles/default/` next to the
# Snakefile (the repository root, so this file) or in the working directory.  Its keys are the
# long command line options without the leading dashes; an option given on the command line
# wins.  It is also loaded under `--profile profiles/slurm[-ci]`, on top of that
# profile, key by key: so it holds only what is right everywhere (no cores, jobs, latencies).
# `--workflow-profile none` skips it; `--workflow-profile profiles/<name>` replaces it.

# Recovery after an interrupted run (Ctrl-C, kill -9, a node or power failure): a plain
# rerun reruns the jobs whose outputs were left incomplete instead of refusing to start
# (see "Interrupted runs" in docs/workflow.md; the stale lock of a killed run is removed by
# workflow/rules/recovery.smk).
rerun-incomplete: true
# outputs of failed jobs are deleted (Snakemake's default, stated here on purpose)
keep-incomplete: false
printshellcmds: true
# print the log files of failed jobs
show-failed-logs: true
# Progress: the jobs' own lines (what each job does, "done in 2.1 s", an error in one line)
# and Snakemake's count of finished jobs ("12 of 40 steps (30%) done"), without Snakemake's
# block of seven lines per job (rule, output, log, jobid, reason, resources) and the host
# header.  Under a cluster executor the blocks are shown (the jobs' own lines go to the
# cluster's logs there; workflow/scripts/_runlocks.py); `snakemake --quiet host` on the
# command line shows them locally too.
quiet: [rules, host]
