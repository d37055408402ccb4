# Snakemake profile: every job of pipelines/Snakefile as a Slurm batch job (pipelines/README.md).
#   pipelines/hexflesh run model.yaml --chunks 8 --profile slurm
# The work folder must be on a file system the compute nodes share; job logs go to
# .snakemake/slurm-logs/ of the folder snakemake runs in.
cluster: "mkdir -p .snakemake/slurm-logs && sbatch --parsable --job-name=hexflesh-{rule} --cpus-per-task={threads} --mem={resources.mem_mb} --output=.snakemake/slurm-logs/{rule}-%j.log"
cluster-cancel: scancel
default-resources:
  - mem_mb=1000
jobs: 64
latency-wait: 30
max-jobs-per-second: 10
