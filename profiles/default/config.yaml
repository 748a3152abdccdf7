# Laptop-safe defaults, loaded automatically (Snakemake's workflow profile: profiles/default).
# Command-line options override these, e.g. `snakemake -c4`.
cores: 2
# A changed script or software environment does not rerun finished (possibly hours-long)
# evolution runs: only newer inputs, changed inputs and changed parameters do.
rerun-triggers: [mtime, input, params]
# A run killed mid-way is rerun, and `evomorph evolve` resumes it from its state file.
rerun-incomplete: true
printshellcmds: true
show-failed-logs: true
