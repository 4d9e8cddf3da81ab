"""All column parts of a study -> one file sorted by (col, row)."""

from passivewalk.study import run_aggregate

run_aggregate(
    snakemake.params.spec,
    list(snakemake.input),
    snakemake.output[0],
    log_path=snakemake.log[0],
    threads=snakemake.threads,
)
