"""Continuation from the seed along the first grid parameter (the spine)."""

from passivewalk.study import run_spine

run_spine(
    snakemake.params.spec,
    snakemake.input.seed,
    snakemake.output[0],
    log_path=snakemake.log[0],
    threads=snakemake.threads,
)
