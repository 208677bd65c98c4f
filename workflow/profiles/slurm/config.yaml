# Snakemake 7 profile for a Slurm cluster (README "Studies"), from the repository root on a
# login node of a cluster whose nodes share the file system:
#   snakemake --profile workflow/profiles/slurm paper
#   snakemake --profile workflow/profiles/slurm sweep --config sweep=workflow/config/sweep.yaml
# Every job (a preparation, a run, a table or chart) is one sbatch job of --cpus-per-task
# {threads}; Slurm's own output of each goes beside the job's log, LOG.slurm (a run: RUN.log
# and RUN.log.slurm). A job that Slurm stops (scancel, its time limit) gets SIGTERM:
# mdem writes its checkpoint and exits 143, and the same command continues it.
cluster: >-
  mkdir -p "$(dirname {log})" &&
  sbatch --parsable
  --job-name=mdem-{rule}
  --cpus-per-task={threads}
  --mem={resources.mem_mb}
  --time={resources.runtime}
  --output={log}.slurm
cluster-status: status.py          # sacct: running, success or failed
cluster-cancel: scancel            # Ctrl-C on snakemake cancels the submitted jobs
jobs: 50                           # jobs queued at once
latency-wait: 60                   # s, for files written on a node to be seen here
max-status-checks-per-second: 1
rerun-incomplete: true             # safe: a run's target is RUN.done, and run_mdem.py sees a complete run
keep-going: true                   # a failed run does not stop the others
printshellcmds: true
default-resources:
  - mem_mb=2000                    # MiB per job (a 15840-disc run needs about 300)
  - runtime=120                    # minutes (sbatch --time); a full-scale run takes 5-10 min on 2 cores
set-threads:
  - run=2                          # mdem run --threads on a node (results do not depend on it)
  - prepare=2
