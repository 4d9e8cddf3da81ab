"""results/report.html: every table and figure with captions and provenance."""

from passivewalk.report import run_report

run_report(
    snakemake.params.manifest,
    snakemake.output[0],
    log_path=snakemake.log[0],
    threads=snakemake.threads,
)
