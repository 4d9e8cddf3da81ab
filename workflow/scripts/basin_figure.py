"""Figure of a basin slice (passivewalk.presentation.figures.plot_basin_slice): PNG and SVG."""

from passivewalk.study import run_basin_figure

run_basin_figure(
    snakemake.input[0],
    list(snakemake.output),
    log_path=snakemake.log[0],
    threads=snakemake.threads,
)
