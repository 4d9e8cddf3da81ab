"""One grid column: continuation along the second grid parameter from the spine."""

from passivewalk.study import run_column

run_column(
    snakemake.params.spec,
    snakemake.params.col,
    snakemake.input.source,
    snakemake.output[0],
    log_path=snakemake.log[0],
    threads=snakemake.threads,
)
