"""Converged fractions of the basin slices and radius statistics of the ray sets."""

from passivewalk.study import run_basin_summary

run_basin_summary(
    list(snakemake.input.slices),
    list(snakemake.input.rays),
    snakemake.output[0],
    log_path=snakemake.log[0],
    threads=snakemake.threads,
)
