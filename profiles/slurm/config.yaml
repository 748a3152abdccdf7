# SLURM cluster profile. Install once with `pip install -e ".[slurm]"`, then on the login node:
#   snakemake --workflow-profile profiles/slurm --configfile config/paper.yaml
# Snakemake submits one SLURM job per rule instance and watches them. Tested with Slurm 22.05.8,
# Snakemake 9.27.1 and snakemake-executor-plugin-slurm 2.8.0; .ci/slurm runs a tiny study
# through this profile on a single-node cluster. Each trap below hangs Snakemake without a word.
#
# Partition and account: uncomment them under default-resources here (or copy this directory,
# edit the copy and pass it to --workflow-profile). Not on the command line: there
# `--default-resources slurm_partition=X` replaces the whole default-resources section (runtime,
# mem_mb and cpus_per_task are lost for every job) and `--set-resources` replaces set-resources.
# A second profile (--profile) does not help either: this workflow profile's sections win.
#
# Snakemake killed (SIGKILL, a lost login session) leaves its lock: the next run stops with
# LockException. Let the jobs it left finish or scancel them (`squeue --me`), then run
# `snakemake --unlock --configfile config/paper.yaml` and the command again.
executor: slurm

# Job status by squeue, not the plugin's default sacct, because squeue works on more clusters:
# - sacct needs SLURM accounting (slurmdbd). Without it sacct fails ("Slurm accounting storage is
#   disabled"), the plugin logs that only at debug level and waits for ever.
# - sacct reports a job cancelled by hand as "CANCELLED by <uid>", which the plugin does not
#   recognise: it waits for ever. squeue says CANCELLED, and the job is retried (below).
# squeue needs no accounting, but shows a finished job only for MinJobAge seconds
# (`scontrol show config | grep MinJobAge`; SLURM's default is 300). The plugin polls at most
# every 180 s, so MinJobAge must be at least 180 s; below 120 s the plugin itself falls back to
# sacct. On a cluster with a shorter MinJobAge, use `slurm-status-command: sacct` (it needs
# accounting) and cancel jobs only through Snakemake (Ctrl-C).
slurm-status-command: squeue
jobs: 120
latency-wait: 60
# A failed, cancelled (scancel) or timed-out job is resubmitted once; an evolution job then
# resumes from its state file. After that, the next snakemake call reruns it (rerun-incomplete).
retries: 1
rerun-triggers: [mtime, input, params]
rerun-incomplete: true
printshellcmds: true
show-failed-logs: true

default-resources:
  # slurm_partition: "<your partition>"
  # slurm_account: "<your account>"
  runtime: 20 # minutes
  mem_mb: 2000
  cpus_per_task: 1

# CPUs of each evolution job (the evaluator's worker processes; results do not depend on it).
# Nodes need at least this many CPUs: on smaller ones the jobs stay PENDING for ever with reason
# PartitionConfig (see `squeue --me`). Change cpus_per_task below with it.
set-threads:
  evolve_population: 4

set-resources:
  evolve_population:
    # paper config: 15,100 evaluations per run, measured ~14 CPU-min (plain) and ~31 CPU-min
    # (rough) per run here, i.e. ~4-9 min on 4 CPUs; 4 h leaves room for slow nodes
    # (a job that runs out of time resumes from its state file when it is rerun).
    runtime: 240
    mem_mb: 4000
    cpus_per_task: 4
  make_terrain:
    runtime: 10
    mem_mb: 2000
  aggregate_runs:
    runtime: 20
    mem_mb: 8000
  compute_stats:
    runtime: 10
  draw_best_bodies:
    runtime: 15
