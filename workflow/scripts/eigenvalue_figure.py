"""Eigenvalues of a study's seed gait in the complex plane: PNG and SVG."""

from passivewalk.study import run_eigenvalue_figure

run_eigenvalue_figure(
    snakemake.params.spec,
    snakemake.input.seed,
    list(snakemake.output),
    log_path=snakemake.log[0],
    threads=snakemake.threads,
)
