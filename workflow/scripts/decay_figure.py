"""Decay of perturbations against C max|lambda|^n (passivewalk.presentation.figures.plot_decay)."""

from passivewalk.study import run_decay_figure

run_decay_figure(
    snakemake.input[0],
    list(snakemake.output),
    log_path=snakemake.log[0],
    threads=snakemake.threads,
)
