"""Figure of a basin slice (passivewalk.figures.plot_basin_slice)."""

from passivewalk.study import run_basin_figure

run_basin_figure(
    snakemake.input[0],
    snakemake.output[0],
    log_path=snakemake.log[0],
    threads=snakemake.threads,
)
