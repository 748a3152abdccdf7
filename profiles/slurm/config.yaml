# SLURM cluster profile: snakemake --workflow-profile profiles/slurm --configfile config/paper.yaml
# Needs the snakemake-executor-plugin-slurm package (pip install snakemake-executor-plugin-slurm).
# Snakemake runs on the login node and submits one SLURM job per rule instance.
executor: slurm
jobs: 120
latency-wait: 60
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
set-threads:
  evolve_population: 4

set-resources:
  evolve_population:
    # paper config: 15,100 evaluations per run, measured ~14 CPU-min (plain) and ~31 CPU-min
    # (rough) per run here, i.e. ~4-9 min on 4 CPUs; 4 h leaves room for slow nodes
    # (a job that runs out of time resumes from its state file on the next snakemake call).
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
