"""Stability map of a grid study (passivewalk.presentation.figures.plot_stability_map): PNG and SVG."""

from passivewalk.study import run_stability_map

run_stability_map(
    snakemake.params.spec,
    snakemake.input[0],
    list(snakemake.output),
    log_path=snakemake.log[0],
    threads=snakemake.threads,
)
