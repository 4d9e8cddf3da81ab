"""Compile (or load) numba's cache once, before any other job runs."""

from passivewalk.study import run_warm_cache

run_warm_cache(snakemake.output[0], log_path=snakemake.log[0], threads=snakemake.threads)
