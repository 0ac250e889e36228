# Snakemake's Slurm executor (snakemake --profile workflow/profiles/slurm): every job an
# sbatch submission with the rule's threads (--cpus-per-task), mem_mb (--mem) and runtime (-t).
# Without accounting (sacct) Snakemake reads a job's state from scontrol, which keeps finished
# jobs for MinJobAge (scripts/slurm-local.sh sets 10 minutes).
# On your cluster: set the partition (and account) below.
slurm: true
jobs: 16                          # jobs queued at once
keep-going: true                  # a failed cell does not stop the others
rerun-incomplete: true            # a killed run resumes: incomplete cells are rerun
latency-wait: 30                  # seconds to wait for a job's files on a shared file system
max-status-checks-per-second: 1
printshellcmds: false
# default-resources: ["slurm_partition=debug", "slurm_account=mylab"]
