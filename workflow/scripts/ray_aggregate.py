"""Every batch of a ray set -> one file sorted by ray, with its summary."""

from passivewalk.study import run_ray_aggregate

run_ray_aggregate(
    snakemake.params.spec,
    snakemake.params.study,
    list(snakemake.input),
    snakemake.output[0],
    log_path=snakemake.log[0],
    threads=snakemake.threads,
)
