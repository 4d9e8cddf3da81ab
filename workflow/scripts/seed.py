"""The study's seed gait (one row)."""

from passivewalk.study import run_seed

run_seed(
    snakemake.params.spec,
    snakemake.output[0],
    log_path=snakemake.log[0],
    threads=snakemake.threads,
)
