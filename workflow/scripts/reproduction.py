"""The reproduced gait beside the published values (CSV)."""

from passivewalk.study import run_reproduction

run_reproduction(
    snakemake.params.spec,
    snakemake.input[0],
    snakemake.output[0],
    log_path=snakemake.log[0],
    threads=snakemake.threads,
)
