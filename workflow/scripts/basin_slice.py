"""A basin slice of a study's seed gait (passivewalk.analyses.basin.slice_grid)."""

from passivewalk.study import run_basin_slice

run_basin_slice(
    snakemake.params.spec,
    snakemake.params.study,
    snakemake.input.seed,
    snakemake.output[0],
    log_path=snakemake.log[0],
    threads=snakemake.threads,
)
