"""One batch of basin radii along random rays (passivewalk.analyses.basin.ray_radii)."""

from passivewalk.study import run_ray_batch

run_ray_batch(
    snakemake.params.spec,
    snakemake.params.study,
    snakemake.params.batch,
    snakemake.input.seed,
    snakemake.output[0],
    log_path=snakemake.log[0],
    threads=snakemake.threads,
)
