"""Decay of perturbations of a study's seed gait (passivewalk.analyses.basin.perturbation_decay)."""

from passivewalk.study import run_decay

run_decay(
    snakemake.params.spec,
    snakemake.params.gait,
    snakemake.input.seed,
    snakemake.output[0],
    log_path=snakemake.log[0],
    threads=snakemake.threads,
)
