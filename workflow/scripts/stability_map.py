"""Heat map of max|eigenvalue| over a study's grid (swap for passivewalk.figures later)."""

from passivewalk.study import run_stability_map

run_stability_map(
    snakemake.params.spec,
    snakemake.input[0],
    snakemake.output[0],
    log_path=snakemake.log[0],
    threads=snakemake.threads,
)
