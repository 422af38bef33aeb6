# SLURM profile for the single-node localhost cluster of ci/slurm-up.sh
# (node = this machine, default partition `debug`, no slurmdbd/accounting).
#
#   ci/slurm-up.sh
#   snakemake --profile profiles/slurm-ci     # from the repo root
#   ci/slurm-down.sh
#
# Snakemake also loads profiles/default on top of it (rerun-incomplete etc.;
# see that file).  `--workflow-profile slurm-ci` works as well (profiles/<name> next to
# the Snakefile) and replaces the default profile instead.

executor: slurm

# The node has 2 CPUs; a few SLURM jobs at a time are enough.
jobs: 4
# Every rule runs single-threaded, so two jobs run side by side (a job asking
# for more CPUs than the node has would be rejected by sbatch).
max-threads: 1
# In cluster mode `cores` is the CPU limit per submitted job/group.
cores: 2
# Cap every job's memory to what the node can give (mem_mb is a per-job limit
# in cluster mode; RealMemory of the node is ~24 GB).  group_slot: see the
# grouping section of profiles/slurm/config.yaml.
resources:
  mem_mb: 4000
  group_slot: 1
set-resource-scopes:
  group_slot: local

default-resources:
  slurm_partition: debug
  mem_mb: 1000
  runtime: 30
set-resources:
  simulate:
    group_slot: 1

# Same grouping as the production profile (see profiles/slurm), small
# enough to show bundling: up to 3 simulate jobs per SLURM job, run one after
# another, the SLURM job asks for 1 CPU and 3 x runtime.
groups:
  simulate: sim
group-components:
  sim: 3

# No slurmdbd: `sacct` fails, and with it the plugin would wait forever.
# squeue works because ci/slurm-up.sh sets MinJobAge=600 (the plugin wants
# MinJobAge >= 3 x the initial status-check delay, and finished jobs must
# still be listed at the next poll).
slurm-status-command: squeue
# Poll job status every 2 s instead of 40 s; each poll that finds no finished
# job adds 10 s to the interval, a finished job resets it to 2 s (the test cluster's
# jobs take seconds: the network test ran 127 s at 5 s, 91 s at 2 s).
slurm-init-seconds-before-status-checks: 2
# Keep the SLURM logs of successful jobs too (tests inspect them):
#   .snakemake/slurm_logs/rule_<rule>/<wildcard values joined by _>/<jobid>.log
#   .snakemake/slurm_logs/group_<group>_<rule>/<jobid>.log
slurm-keep-successful-logs: true

latency-wait: 5
retries: 0
rerun-incomplete: true
printshellcmds: true
show-failed-logs: true
keep-going: false
