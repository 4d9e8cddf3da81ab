"""GIF of a study's seed gait walking (passivewalk.presentation.animation.animate_walker)."""

from passivewalk.study import run_animation

run_animation(
    snakemake.params.spec,
    snakemake.params.gait,
    snakemake.input.seed,
    snakemake.output[0],
    log_path=snakemake.log[0],
    threads=snakemake.threads,
)
