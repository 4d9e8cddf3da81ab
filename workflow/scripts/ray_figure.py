"""Distribution of basin radii (passivewalk.presentation.figures.plot_ray_radii): PNG and SVG."""

from passivewalk.study import run_ray_figure

run_ray_figure(
    snakemake.input[0],
    list(snakemake.output),
    log_path=snakemake.log[0],
    threads=snakemake.threads,
)
