"""The paper's Fig. 2 for a study's seed gait (simulate_gait + plot_gait): PNG and SVG."""

from passivewalk.study import run_gait_figure

run_gait_figure(
    snakemake.params.spec,
    snakemake.params.gait,
    snakemake.input.seed,
    list(snakemake.output),
    log_path=snakemake.log[0],
    threads=snakemake.threads,
)
